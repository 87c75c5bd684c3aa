#include "hal/loopback/loopback_can_bus.hpp"
#include "tests/unit/hal/contract/contract_backend.hpp"

namespace busrange::hal::contract {
namespace {

class LoopbackBackend final : public Backend {
 public:
  LoopbackBackend() { a_.connect_to(b_); }
  CanBus& tx() override { return a_; }
  CanBus& rx() override { return b_; }
  void Inject(const CanFrame& frame) override { (void)b_.inject_received(frame); }

 private:
  LoopbackCanBus<256> a_;
  LoopbackCanBus<256> b_;
};

}  // namespace

std::unique_ptr<Backend> MakeLoopback() { return std::make_unique<LoopbackBackend>(); }

}  // namespace busrange::hal::contract
