// The visiting order's pod groups in earlier versions (src/fieldsim/visit_order.cpp) were indexed
// by pod id in a vector sized by the pod count: a pod id the count does not cover writes past the
// end. AddressSanitizer must report "heap-buffer-overflow".
#include <cstdio>
#include <cstdlib>
#include <vector>

int main(int argc, char** argv) {
  const int pods = argc > 1 ? std::atoi(argv[1]) : 2;
  const int pod_id = argc > 2 ? std::atoi(argv[2]) : 2;
  std::vector<int> members_per_pod(static_cast<std::size_t>(pods), 0);
  members_per_pod.data()[pod_id] += 1;
  std::printf("%d\n", members_per_pod[0]);
}
