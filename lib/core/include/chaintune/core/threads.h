#pragma once
// The worker-thread count a user may ask for. oneTBB's task_arena crashes on counts in the tens
// of thousands (oneTBB's arena crashed at 70000 threads in a test), so every reader of a thread count bounds it
// here, before oneTBB sees it. 0 means every core.

namespace chaintune {

inline constexpr int kMaxThreads = 4096;

// "an integer in [0, 4096] (0 = every core)": the one wording of that range.
inline constexpr const char* kThreadsExpected = "an integer in [0, 4096] (0 = every core)";

[[nodiscard]] constexpr bool threads_in_range(long long threads) { return threads >= 0 && threads <= kMaxThreads; }

}  // namespace chaintune
