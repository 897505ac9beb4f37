// Two float-to-int conversions of unchecked values in earlier versions: the duplicate check's cell
// of x = 1e300 (src/field/field_io.cpp) and the cycles per day of a 0.6 ms flight
// (src/fieldsim/simulation.cpp, plan_cycles). GCC's -fsanitize=undefined leaves this check out;
// HELIODRONE_SANITIZE adds float-cast-overflow, and the sanitizer build must report it.
#include <cmath>
#include <cstdio>
#include <cstdlib>

int main(int argc, char** argv) {
  const double x_m = argc > 1 ? std::atof(argv[1]) : 1e300;
  const double flight_s = argc > 2 ? std::atof(argv[2]) : 6e-7;
  const int cycles = static_cast<int>(std::ceil(4066.0 / flight_s));
  const long long cell = static_cast<long long>(std::floor(x_m / 1e-3));
  std::printf("cycles %d cell %lld\n", cycles, cell);
}
