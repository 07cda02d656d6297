// Shutdown must turn SIGINT into a clean stop even when the signal lands on a thread that a
// library started before main (OpenBLAS's pthread build does, and it has the signals unblocked):
// seen as services dying of SIGINT once Debian's OpenBLAS became the system BLAS.
#include <pthread.h>
#include <chrono>
#include <csignal>
#include <cstdlib>
#include <thread>

#include <gtest/gtest.h>

#include "datethin/dds/waitset.hpp"

namespace {

// Runs in a gtest death-test child: a thread with every signal unblocked exists before install(),
// then SIGINT is sent to exactly that thread. Exit 0 only if Shutdown saw it.
[[noreturn]] void signal_a_thread_made_before_install() {
  std::atomic<bool> stop{false};
  sigset_t none;
  sigemptyset(&none);
  pthread_sigmask(SIG_SETMASK, &none, nullptr);
  std::thread early([&] {
    while (!stop) std::this_thread::sleep_for(std::chrono::milliseconds(5));
  });
  datethin::dds::Shutdown::install();
  pthread_kill(early.native_handle(), SIGINT);
  for (int i = 0; i < 400 && !datethin::dds::Shutdown::requested(); ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  const bool seen =
      datethin::dds::Shutdown::requested() && datethin::dds::Shutdown::signal_received() == SIGINT;
  stop = true;
  early.join();
  std::_Exit(seen ? 0 : 3);
}

}  // namespace

TEST(ShutdownDeathTest, SigintOnAThreadStartedBeforeInstallStopsCleanly) {
  GTEST_FLAG_SET(death_test_style, "threadsafe");
  EXPECT_EXIT(signal_a_thread_made_before_install(), testing::ExitedWithCode(0), "");
}
