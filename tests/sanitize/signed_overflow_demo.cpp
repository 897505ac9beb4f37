// The duplicate check's cell key in earlier versions (src/field/field_io.cpp): a * 1000003 + b on
// cells of 1 mm overflows a long long from |x| around 9.2e9 m. Run with that x; the sanitizer
// build must report "signed integer overflow" (a test in tests/sanitize/CMakeLists.txt).
#include <cmath>
#include <cstdio>
#include <cstdlib>

int main(int argc, char** argv) {
  const double x_m = argc > 1 ? std::atof(argv[1]) : 9.3e9;
  const long long cx = static_cast<long long>(std::floor(x_m / 1e-3));
  const long long key = cx * 1000003LL + cx;
  std::printf("key %lld\n", key);
}
