#pragma once
// Test peers on pseudo-terminals: an openpty() pair whose master the test writes and reads
// (the driver opens the slave path, as it would a USB adapter), a socat-linked pair of ptys
// for peers that need a path of their own (python-can, a libmodbus RTU server), and a child
// process runner.

#include <fcntl.h>
#include <pty.h>
#include <signal.h>
#include <sys/wait.h>
#include <termios.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <string>
#include <thread>
#include <vector>

namespace calstand::drivers::testing {

class OpenPty {
 public:
  OpenPty() {
    char name[256] = {};
    termios tio{};
    cfmakeraw(&tio);
    if (::openpty(&master_, &slave_, name, &tio, nullptr) == 0) path_ = name;
  }
  ~OpenPty() {
    close_master();
    if (slave_ >= 0) ::close(slave_);
  }
  bool ok() const { return !path_.empty(); }
  const std::string& slave_path() const { return path_; }
  int master() const { return master_; }
  void write_all(const std::string& bytes) const {
    size_t done = 0;
    while (done < bytes.size()) {
      const ssize_t n = ::write(master_, bytes.data() + done, bytes.size() - done);
      if (n <= 0) return;
      done += static_cast<size_t>(n);
    }
  }
  // What the driver wrote, waiting up to timeout for at least `want` bytes.
  std::string read_some(size_t want, std::chrono::milliseconds timeout) const {
    std::string out;
    const auto end = std::chrono::steady_clock::now() + timeout;
    const int flags = ::fcntl(master_, F_GETFL);
    ::fcntl(master_, F_SETFL, flags | O_NONBLOCK);
    while (out.size() < want && std::chrono::steady_clock::now() < end) {
      char buf[256];
      const ssize_t n = ::read(master_, buf, sizeof buf);
      if (n > 0)
        out.append(buf, static_cast<size_t>(n));
      else
        std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
    ::fcntl(master_, F_SETFL, flags);
    return out;
  }
  void close_master() {
    if (master_ >= 0) ::close(master_);
    master_ = -1;
  }
  // The test keeps no slave fd open of its own, so that closing the master is a hang-up the
  // driver sees.
  void close_slave() {
    if (slave_ >= 0) ::close(slave_);
    slave_ = -1;
  }

 private:
  int master_ = -1, slave_ = -1;
  std::string path_;
};

class ChildProcess {
 public:
  explicit ChildProcess(std::vector<std::string> argv) {
    pid_ = ::fork();
    if (pid_ == 0) {
      std::vector<char*> args;
      for (auto& a : argv) args.push_back(a.data());
      args.push_back(nullptr);
      ::execvp(args[0], args.data());
      ::_exit(127);
    }
  }
  ~ChildProcess() { terminate(); }
  void terminate() {
    if (pid_ > 0) {
      ::kill(pid_, SIGTERM);
      ::waitpid(pid_, nullptr, 0);
      pid_ = -1;
    }
  }
  // Exit status once it has ended by itself within timeout; -1 otherwise.
  int wait_exit(std::chrono::milliseconds timeout) {
    const auto end = std::chrono::steady_clock::now() + timeout;
    while (pid_ > 0 && std::chrono::steady_clock::now() < end) {
      int status = 0;
      if (::waitpid(pid_, &status, WNOHANG) == pid_) {
        pid_ = -1;
        return WIFEXITED(status) ? WEXITSTATUS(status) : 128;
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
    return -1;
  }

 private:
  pid_t pid_ = -1;
};

class SocatPair {
 public:
  explicit SocatPair(const std::string& tag)
      : dir_(std::filesystem::temp_directory_path() /
             ("calstand-" + tag + "-" + std::to_string(::getpid()))) {
    std::filesystem::create_directories(dir_);
    a_ = (dir_ / "a").string();
    b_ = (dir_ / "b").string();
    socat_ = std::make_unique<ChildProcess>(std::vector<std::string>{
        "socat", "pty,raw,echo=0,link=" + a_, "pty,raw,echo=0,link=" + b_});
    for (int i = 0; i < 300 && !ready(); ++i) {
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
  }
  ~SocatPair() {
    socat_.reset();
    std::filesystem::remove_all(dir_);
  }
  bool ready() const { return std::filesystem::exists(a_) && std::filesystem::exists(b_); }
  const std::string& a() const { return a_; }
  const std::string& b() const { return b_; }

 private:
  std::filesystem::path dir_;
  std::string a_, b_;
  std::unique_ptr<ChildProcess> socat_;
};

}  // namespace calstand::drivers::testing
