// A TCP port on the loopback that is free now, for starting a ROS master of one's own.
//
// Drawn below the kernel's ephemeral range (net.ipv4.ip_local_port_range), where no outgoing
// connection is ever given a port: a ROS graph makes many short XML-RPC connections, and the
// TIME_WAIT each leaves on its ephemeral port refuses a master's bind there for a minute, even with
// SO_REUSEADDR. scripts/free_port.py draws the same way for the scripts.
#pragma once

#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <fstream>
#include <random>

namespace uav_dqn {

// Whether nothing at all holds PORT: a socket without SO_REUSEADDR binds it on every interface.
inline bool portIsFree(int port) {
  const int s = socket(AF_INET, SOCK_STREAM, 0);
  if (s < 0) return false;
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_addr.s_addr = htonl(INADDR_ANY);
  a.sin_port = htons(static_cast<uint16_t>(port));
  const bool ok = bind(s, reinterpret_cast<sockaddr*>(&a), sizeof(a)) == 0;
  close(s);
  return ok;
}

inline int freePort() {
  int ephemeral_low = 32768;  // Linux's default when the file cannot be read
  std::ifstream("/proc/sys/net/ipv4/ip_local_port_range") >> ephemeral_low;
  const int low = ephemeral_low > 24000 ? 20000 : 1024;
  if (ephemeral_low - low >= 1000) {
    std::mt19937 draw(std::random_device{}());
    std::uniform_int_distribution<int> port(low, ephemeral_low - 1);
    for (int tries = 0; tries < 200; ++tries) {
      const int p = port(draw);
      if (p != 11311 && portIsFree(p)) return p;
    }
  }
  // A machine whose ephemeral range starts low: a port the kernel gives, free now.
  const int s = socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  a.sin_port = 0;
  bind(s, reinterpret_cast<sockaddr*>(&a), sizeof(a));
  socklen_t len = sizeof(a);
  getsockname(s, reinterpret_cast<sockaddr*>(&a), &len);
  close(s);
  return ntohs(a.sin_port);
}

}  // namespace uav_dqn
