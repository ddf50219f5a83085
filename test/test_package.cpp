// The package as catkin sees it: catkin_lint (Debian's catkin-lint, which scripts/setup.sh
// installs) finds no error and no warning in package.xml and CMakeLists.txt, e.g. a script that is
// executable but not installed, a dependency used but not declared, or a target not installed.
#include <gtest/gtest.h>

#include <cstdio>
#include <string>

TEST(Package, CatkinLintFindsNoWarning) {
  const std::string cmd = std::string("catkin_lint -W1 --strict ") + UAV_DQN_SOURCE_DIR + " 2>&1";
  std::string out;
  FILE* p = popen(cmd.c_str(), "r");
  ASSERT_NE(p, nullptr);
  char buf[512];
  while (std::fgets(buf, sizeof buf, p)) out += buf;
  const int status = pclose(p);
  EXPECT_EQ(status, 0) << cmd << ":\n" << out;
  EXPECT_NE(out.find("checked 1 packages"), std::string::npos) << "catkin_lint did not check the package:\n" << out;
}
