// A whole file as a string, for tests that read logs, reports and configs ("" when it is missing).
#pragma once

#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>

inline std::string fileText(const std::filesystem::path& p) {
  std::ifstream f(p);
  return std::string((std::istreambuf_iterator<char>(f)), {});
}
