// Negative test of the forbidden-symbol check (target.symbols_selftest): each function
// here pulls in one thing the firmware core must never reference. Never linked into an
// image; only scanned with arm-none-eabi-nm / objdump, which must report every one.
// (Test code: the floating point below is the point of the probe.)
#include <cstdint>
#include <cstdlib>
#include <new>

extern "C" {
void* probe_malloc(std::size_t n) noexcept { return std::malloc(n); }
void probe_free(void* p) noexcept { std::free(p); }
std::int64_t probe_div64(std::int64_t a, std::int64_t b) noexcept { return a / b; }
double probe_double_mul(double a, double b) noexcept { return a * b; }
float probe_float_mul(float a, float b) noexcept { return a * b; }
}

int* probe_new() { return new int(1); }
