// Shared CppUTest main for the unit-test executables.
#include <CppUTest/CommandLineTestRunner.h>
#include <CppUTest/MemoryLeakWarningPlugin.h>

int main(int argc, char** argv) {
  // CppUTest's leak detector replaces the global new/delete; its default table is not
  // thread-safe, and the batch runner's thread pool (test_batch) allocates from several
  // threads at once: that corrupted the table (intermittent crashes and hangs in
  // MemoryLeakDetectorTable). The thread-safe overloads take a mutex per allocation.
  MemoryLeakWarningPlugin::turnOnThreadSafeNewDeleteOverloads();
  return CommandLineTestRunner::RunAllTests(argc, argv);
}
