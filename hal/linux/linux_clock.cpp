// Linux monotonic clock and timerfd period tick.
#include "hal/linux/linux_clock.hpp"

#include <poll.h>
#include <sys/timerfd.h>
#include <time.h>
#include <unistd.h>

#include <cerrno>

namespace hal {

namespace {

std::uint64_t monotonic_us() noexcept {
  timespec ts{};
  ::clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<std::uint64_t>(ts.tv_sec) * 1000000u + static_cast<std::uint64_t>(ts.tv_nsec) / 1000u;
}

timespec to_timespec(std::uint64_t us) noexcept {
  timespec ts{};
  ts.tv_sec = static_cast<time_t>(us / 1000000u);
  ts.tv_nsec = static_cast<long>((us % 1000000u) * 1000u);
  return ts;
}

}  // namespace

std::uint64_t LinuxClock::now_us() const noexcept { return monotonic_us(); }

LinuxPeriodicTick::~LinuxPeriodicTick() { stop(); }

bool LinuxPeriodicTick::start(std::uint32_t period_us) noexcept { return start_at(monotonic_us(), period_us); }

bool LinuxPeriodicTick::start_at(std::uint64_t t0, std::uint32_t period_us) noexcept {
  stop();
  if (period_us == 0) {
    last_errno_ = EINVAL;
    return false;
  }
  const int fd = ::timerfd_create(CLOCK_MONOTONIC, TFD_NONBLOCK | TFD_CLOEXEC);
  if (fd < 0) {
    last_errno_ = errno;
    return false;
  }
  // Absolute first expiry t0 (start(): now, so period 0 is reported at once); the
  // following expiries are t0 + n * period with no accumulated drift.
  itimerspec spec{};
  spec.it_value = to_timespec(t0);
  spec.it_interval = to_timespec(period_us);
  if (::timerfd_settime(fd, TFD_TIMER_ABSTIME, &spec, nullptr) != 0) {
    last_errno_ = errno;
    ::close(fd);
    return false;
  }
  fd_ = fd;
  period_us_ = period_us;
  next_ = 0;
  t0_us_ = t0;
  last_errno_ = 0;
  return true;
}

void LinuxPeriodicTick::stop() noexcept {
  if (fd_ >= 0) ::close(fd_);
  fd_ = -1;
}

TickStatus LinuxPeriodicTick::poll(Tick& out) noexcept {
  if (fd_ < 0) return TickStatus::stopped;
  std::uint64_t expirations = 0;
  const ssize_t n = ::read(fd_, &expirations, sizeof expirations);
  if (n < 0) {
    if (errno == EAGAIN || errno == EWOULDBLOCK || errno == EINTR) return TickStatus::not_yet;
    last_errno_ = errno;
    return TickStatus::error;
  }
  if (n != static_cast<ssize_t>(sizeof expirations) || expirations == 0) return TickStatus::error;
  const auto k = static_cast<std::uint32_t>(expirations);
  out.number = next_ + k - 1u;
  out.missed = k - 1u;
  out.start_us = t0_us_ + static_cast<std::uint64_t>(out.number) * period_us_;
  next_ += k;
  return TickStatus::new_period;
}

TickStatus LinuxPeriodicTick::wait(Tick& out) noexcept {
  for (;;) {
    const TickStatus s = poll(out);
    if (s != TickStatus::not_yet) return s;
    pollfd p{fd_, POLLIN, 0};
    if (::poll(&p, 1, -1) < 0 && errno != EINTR) {
      last_errno_ = errno;
      return TickStatus::error;
    }
  }
}

}  // namespace hal
