// A deliberate heap or exception-runtime use, linked like the application image
// (ecu_app_m4f.elf: the same libraries and link options). Each variant must FAIL to link
// (ctest ecu_app_heap_trap): the trap is the wrapped, never defined allocation and exception
// symbols (firmware/target/CMakeLists.txt).
#include <cstdlib>
#include <string_view>
#include <vector>

volatile std::size_t g_index = 3;

extern "C" int ecu_main() {
#if BUSRANGE_HEAP_VIOLATION == 1  // operator new, through a container
  std::vector<int> v;
  v.push_back(1);
  return v[0];
#elif BUSRANGE_HEAP_VIOLATION == 2  // malloc itself
  void* p = std::malloc(16);
  std::free(p);
  return p != nullptr ? 0 : 1;
#elif BUSRANGE_HEAP_VIOLATION == 3  // the exception runtime: a checked access throws std::out_of_range
  const std::string_view s("ab");
  return s.at(g_index);
#else
#error "BUSRANGE_HEAP_VIOLATION: 1 new, 2 malloc, 3 exceptions"
#endif
}
