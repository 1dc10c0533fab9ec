#pragma once
// SCHED_FIFO for the calling thread, asked once and checked (never assumed): the haptic loop,
// the serial driver's I/O thread and the simulated device's thread ask it the same way.
#include <pthread.h>
#include <sched.h>

namespace ctr::core {

struct FifoGrant {
  bool granted = false;  ///< the thread now runs SCHED_FIFO
  int priority = 0;      ///< the priority it got (0 when refused)
  int error = 0;         ///< pthread_setschedparam's error when refused (0: none)
};

/// Asks SCHED_FIFO at `priority` for the calling thread and reads back what it runs with.
inline FifoGrant requestFifo(int priority) {
  sched_param sp{};
  sp.sched_priority = priority;
  FifoGrant g;
  g.error = pthread_setschedparam(pthread_self(), SCHED_FIFO, &sp);
  int policy = 0;
  sched_param got{};
  pthread_getschedparam(pthread_self(), &policy, &got);
  if (g.error == 0 && policy == SCHED_FIFO) {
    g.granted = true;
    g.priority = got.sched_priority;
  }
  return g;
}

}  // namespace ctr::core
