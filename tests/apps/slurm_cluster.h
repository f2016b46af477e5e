// A private one-node Slurm (scripts/slurm-local.sh) for one test: its own folder and free ports,
// so tests running side by side each have their own; stopped when the test ends.
#pragma once

#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <string>

#include "cli.h"

namespace doppel::testing {

// A TCP port nobody listens on now (the kernel's pick).
inline int free_port() {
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

class SlurmCluster {
 public:
  explicit SlurmCluster(const TempDir& dir) : dir_(dir), folder_(dir / "cluster") {
    env_ = "DOPPEL_SLURM_DIR=" + quote(folder_.string()) + " DOPPEL_SLURM_CTLD_PORT=" + std::to_string(free_port()) +
           " DOPPEL_SLURM_SLURMD_PORT=" + std::to_string(free_port()) + " SLURM_CONF=" +
           quote((folder_ / "slurm.conf").string());
    const Shell r = sh(env_ + " " + script() + " start", dir_);
    started_ = r.status == 0;
    EXPECT_TRUE(started_) << "the one-node Slurm did not start: " << r.err;
  }
  ~SlurmCluster() { sh(env_ + " " + script() + " stop", dir_); }
  bool started() const { return started_; }
  // Prefix for a command line that talks to this cluster (sbatch & co. read SLURM_CONF).
  const std::string& env() const { return env_; }

 private:
  static std::string script() { return quote((source_dir() / "scripts" / "slurm-local.sh").string()); }
  const TempDir& dir_;
  std::filesystem::path folder_;
  std::string env_;
  bool started_ = false;
};

}  // namespace doppel::testing
