#ifndef ROOMCAT_TESTS_SERVER_TCP_BLACKHOLE_H_
#define ROOMCAT_TESTS_SERVER_TCP_BLACKHOLE_H_

// A TCP proxy on loopback in front of a server that can go silent: while
// cut, it keeps every connection open and accepts new ones, but reads and
// discards what either side sends. That is a partition that loses packets
// and sends no reset (what `docker network disconnect` does to a
// container's peers), which neither side can tell from a quiet connection
// without keepalive.

#include <atomic>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

namespace roomcat::servertest {

class TcpBlackhole {
 public:
  // Listens on 127.0.0.1 (a free port) and forwards to 127.0.0.1:target_port.
  explicit TcpBlackhole(int target_port);
  ~TcpBlackhole();  // closes every connection, joins every thread

  TcpBlackhole(const TcpBlackhole&) = delete;
  TcpBlackhole& operator=(const TcpBlackhole&) = delete;

  std::string address() const { return "127.0.0.1:" + std::to_string(port_); }
  void Cut() { cut_ = true; }
  void Heal() { cut_ = false; }
  int connections() const { return accepted_.load(); }

 private:
  void AcceptLoop();
  // Copies (or, while cut, drops) bytes both ways until either side closes.
  void Pump(int client, int server);

  const int target_port_;
  int listen_fd_ = -1;
  int port_ = 0;
  int stop_pipe_[2] = {-1, -1};  // readable once the destructor runs
  std::atomic<bool> cut_{false};
  std::atomic<int> accepted_{0};
  std::mutex mutex_;
  std::vector<std::thread> pumps_;  // guarded by mutex_
  std::thread acceptor_;
};

}  // namespace roomcat::servertest

#endif  // ROOMCAT_TESTS_SERVER_TCP_BLACKHOLE_H_
