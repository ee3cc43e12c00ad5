// ThreadSanitizer suppressions for the runtime tests (TSan builds only).
//
// moodycamel::ConcurrentQueue publishes a reused block with relaxed loads of
// its empty flags followed by std::atomic_thread_fence(acquire), which is valid
// C++ but which TSan does not model (GCC says so: "atomic_thread_fence is not
// supported with -fsanitize=thread"). TSan then reports the producer's write
// into a reused slot as racing with the consumer's earlier read of it. Races
// with a frame inside moodycamel's header are suppressed: by its file, and by
// its class where the symbolizer finds no file for the frame (a CI run of
// 2026-12-23 reported `ExplicitProducer::enqueue` against `try_dequeue` with
// no file: the same fence-based publication, cameron314/concurrentqueue#254);
// everything our code does with the items it pops is still checked.
#if defined(ARFLUID_TSAN)
extern "C" const char* __tsan_default_suppressions() {
  return "race:concurrentqueue/concurrentqueue.h\n"
         // The same frames where the symbolizer finds no file for them (it then names the class).
         "race:moodycamel::ConcurrentQueue\n";
}
#endif
