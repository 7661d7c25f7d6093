#pragma once
// A mutex with priority inheritance, for locks that a real-time control thread shares with threads
// of normal priority (a planning worker's mailbox, a ROS node's state).

#include <pthread.h>

namespace flatnav::detail {

/// A pthread mutex with PTHREAD_PRIO_INHERIT: while a thread on SCHED_FIFO waits for it, its holder
/// runs at the waiter's priority until it lets go, and so does whatever the holder waits for in turn.
/// With a std::mutex, a holder of normal priority could be preempted by any other thread meanwhile,
/// and the real-time waiter waited for that too (milliseconds, at times). Lockable, so it serves
/// std::lock_guard, std::unique_lock and std::condition_variable_any.
class PiMutex {
 public:
  PiMutex() {
    pthread_mutexattr_t attributes;
    pthread_mutexattr_init(&attributes);
    pthread_mutexattr_setprotocol(&attributes, PTHREAD_PRIO_INHERIT);
    pthread_mutex_init(&mutex_, &attributes);
    pthread_mutexattr_destroy(&attributes);
  }
  ~PiMutex() { pthread_mutex_destroy(&mutex_); }
  PiMutex(const PiMutex&) = delete;
  PiMutex& operator=(const PiMutex&) = delete;
  void lock() { pthread_mutex_lock(&mutex_); }
  bool try_lock() { return pthread_mutex_trylock(&mutex_) == 0; }
  void unlock() { pthread_mutex_unlock(&mutex_); }

 private:
  pthread_mutex_t mutex_;
};

}  // namespace flatnav::detail
