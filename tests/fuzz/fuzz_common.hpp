// Shared helpers of the libFuzzer targets (tests/fuzz, docs/design.md "Fuzzing"):
// a byte reader that never fails (missing bytes read as 0) and the abort used for a
// broken invariant (libFuzzer and ASan report an abort as a crash, with the input).
#pragma once

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>

#include "hal/can_frame.hpp"

namespace fuzz {

class Bytes {
 public:
  Bytes(const std::uint8_t* d, std::size_t n) noexcept : d_(d), n_(n) {}
  [[nodiscard]] bool empty() const noexcept { return i_ >= n_; }
  [[nodiscard]] std::size_t left() const noexcept { return i_ < n_ ? n_ - i_ : 0; }
  std::uint8_t u8() noexcept { return i_ < n_ ? d_[i_++] : 0; }
  std::uint16_t u16() noexcept { return static_cast<std::uint16_t>(u8() | (u8() << 8)); }
  std::uint32_t u32() noexcept { return static_cast<std::uint32_t>(u16()) | (static_cast<std::uint32_t>(u16()) << 16); }
  std::uint64_t u64() noexcept { return static_cast<std::uint64_t>(u32()) | (static_cast<std::uint64_t>(u32()) << 32); }

 private:
  const std::uint8_t* d_;
  std::size_t n_;
  std::size_t i_{0};
};

/// A CAN frame from 12 bytes: id (2 bytes: 11 bits, bit 14 extended, bit 15 remote; an
/// extended id takes 2 more bytes), len (any value 0..15: invalid ones included), data.
inline hal::CanFrame frame(Bytes& b) noexcept {
  hal::CanFrame f;
  const std::uint16_t id = b.u16();
  f.extended = (id & 0x4000u) != 0u;
  f.remote = (id & 0x8000u) != 0u;
  f.id = f.extended ? ((static_cast<std::uint32_t>(id & 0x3FFFu) << 16) | b.u16()) & hal::CanFrame::ext_id_mask
                    : id & hal::CanFrame::std_id_mask;
  f.len = static_cast<std::uint8_t>(b.u8() & 0x0Fu);
  for (auto& x : f.data) x = b.u8();
  return f;
}

[[noreturn]] inline void fail(const char* what, const char* file, int line) noexcept {
  std::fprintf(stderr, "fuzz invariant broken at %s:%d: %s\n", file, line, what);
  std::abort();
}

}  // namespace fuzz

#define FUZZ_CHECK(cond)                                   \
  do {                                                     \
    if (!(cond)) ::fuzz::fail(#cond, __FILE__, __LINE__);  \
  } while (0)
