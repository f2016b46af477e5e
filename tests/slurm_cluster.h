// A private one-node Slurm (scripts/slurm-local.sh) for one test: its own folder and free ports,
// so tests running side by side each have their own; stopped when the test ends. While it runs,
// SLURM_CONF points this process (and what it starts) at it.
#pragma once

#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <string>

#include <gtest/gtest.h>

#include "testing.h"

namespace doppel::testing {

class SlurmCluster {
 public:
  explicit SlurmCluster(const TempDir& dir) : folder_(dir / "cluster") {
    const std::string conf = (folder_ / "slurm.conf").string();
    env_ = "DOPPEL_SLURM_DIR='" + folder_.string() + "' DOPPEL_SLURM_CTLD_PORT=" + std::to_string(free_port()) +
           " DOPPEL_SLURM_SLURMD_PORT=" + std::to_string(free_port()) + " SLURM_CONF='" + conf + "'";
    const std::string log = (dir / "slurm-local.log").string();
    started_ = std::system((env_ + " '" + script() + "' start >/dev/null 2>'" + log + "'").c_str()) == 0;
    EXPECT_TRUE(started_) << "the one-node Slurm did not start; see " << log;
    ::setenv("SLURM_CONF", conf.c_str(), 1);
  }
  ~SlurmCluster() {
    std::system((env_ + " '" + script() + "' stop >/dev/null 2>&1").c_str());
    ::unsetenv("SLURM_CONF");
  }
  bool started() const { return started_; }
  // Prefix for a command line that talks to this cluster (sbatch & co. read SLURM_CONF).
  const std::string& env() const { return env_; }

 private:
  // A TCP port nobody listens on now (the kernel's pick).
  static int free_port() {
    const int fd = ::socket(AF_INET, SOCK_STREAM, 0);
    sockaddr_in a{};
    a.sin_family = AF_INET;
    a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    socklen_t n = sizeof a;
    ::bind(fd, reinterpret_cast<sockaddr*>(&a), sizeof a);
    ::getsockname(fd, reinterpret_cast<sockaddr*>(&a), &n);
    ::close(fd);
    return ntohs(a.sin_port);
  }
  static std::string script() { return (source_dir() / "scripts" / "slurm-local.sh").string(); }

  std::filesystem::path folder_;
  std::string env_;
  bool started_ = false;
};

}  // namespace doppel::testing
