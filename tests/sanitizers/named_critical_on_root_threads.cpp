// A reproducer without the project's code, for RELIABILITY.md: three
// threads of their own (as chuted's runs are) each open OpenMP teams of two
// whose threads pass a named critical section. Clang 14's OpenMP runtime
// under ThreadSanitizer crashes in __kmpc_end_critical in most runs, with
// or without the Archer tool; without ThreadSanitizer it never does. The
// contact loop's summary therefore takes no lock (engine/chute/contact_forces.cpp).
//
//   clang++-14 -fsanitize=thread -fopenmp -g -O1 named_critical_on_root_threads.cpp -o critical-tsan
//   clang++-14 -fopenmp -g -O1 named_critical_on_root_threads.cpp -o critical-plain
//   for i in 1 2 3 4 5; do ./critical-tsan; echo "exit $?"; done    # 66 with a SEGV report, mostly
//   for i in 1 2 3 4 5; do ./critical-plain; echo "exit $?"; done   # 0
#include <cstdio>
#include <thread>
#include <vector>

void open_teams() {
  for (int round = 0; round < 2000; ++round) {
    double total = 0.0;
#pragma omp parallel num_threads(2)
    {
#pragma omp critical(a_named_section)
      total += 1.0;
    }
    if (total != 2.0) std::printf("round %d: %g\n", round, total);
  }
}

int main() {
  std::vector<std::thread> roots;
  for (int i = 0; i < 3; ++i) roots.emplace_back(open_teams);
  for (std::thread& root : roots) root.join();
  std::puts("done");
}
