// The backends the CanBus contract suite runs against. Each provides a transmitting and
// a receiving bus (the same object where the backend loops back) and a way to put
// frames on the wire that Send refuses (error frames).
#pragma once

#include <memory>
#include <ostream>
#include <string>

#include "hal/can_bus.hpp"

namespace busrange::hal::contract {

class Backend {
 public:
  virtual ~Backend() = default;
  // Empty if the backend works here, else why not (the test is skipped with it).
  virtual std::string Unavailable() { return {}; }
  virtual CanBus& tx() = 0;
  virtual CanBus& rx() = 0;
  // Makes what tx sent visible to rx (a log backend closes the log and starts the replay).
  virtual void Deliver() {}
  // Puts a frame on the wire from outside, without Send's checks.
  virtual void Inject(const CanFrame& frame) = 0;
  // A finite source ends with kEndOfStream instead of kWouldBlock/kTimeout.
  virtual bool finite() const { return false; }
  virtual bool supports_fd() const { return true; }
  // Waits in real time (a timeout really takes that long).
  virtual bool real_time() const { return false; }
};

using BackendFactory = std::unique_ptr<Backend> (*)();

struct BackendParam {
  const char* name;
  BackendFactory make;
};
// GoogleTest prints parameters with this (else as raw bytes in ctest's test names).
inline void PrintTo(const BackendParam& param, std::ostream* os) { *os << param.name; }

std::unique_ptr<Backend> MakeLoopback();
std::unique_ptr<Backend> MakeReplay();
std::unique_ptr<Backend> MakeSocketCan();
std::string CanInterface();  // the vcan interface the SocketCAN tests use

}  // namespace busrange::hal::contract
