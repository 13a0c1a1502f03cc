// A transport around another one (a decorator): every call goes to the inner transport unless a
// derived class overrides it. The base of the transports that add something to another one (the
// SocketCAN bus around the bus master, the bring-up program's fault injection). Generic over the arm's
// joint count N (namespace generic; the name without N is the 7-joint one).
#pragma once

#include <memory>

#include "loop/transport.hpp"

namespace loop {

namespace generic {

template <int N>
class ForwardingTransport : public Transport<N> {
 public:
  using Transport = generic::Transport<N>;
  using Measurement = generic::Measurement<N>;
  using VectorQ = solver::generic::VectorQ<N>;
  explicit ForwardingTransport(std::unique_ptr<Transport> inner) noexcept : inner_(std::move(inner)) {}

  const char* name() const noexcept override { return inner_->name(); }
  std::string describe_start() const override { return inner_->describe_start(); }
  bool start(double timeout_s, Measurement& first, std::string& error) override {
    return inner_->start(timeout_s, first, error);
  }
  std::string describe() const override { return inner_->describe(); }
  RxStatus receive(std::int64_t deadline_ns, Measurement& m) noexcept override { return inner_->receive(deadline_ns, m); }
  bool send(const VectorQ& tau_wire) noexcept override { return inner_->send(tau_wire); }
  bool robot_adds_gravity() const noexcept override { return inner_->robot_adds_gravity(); }
  bool paced_by_robot() const noexcept override { return inner_->paced_by_robot(); }
  bool may_command() const noexcept override { return inner_->may_command(); }
  std::uint8_t state_code() const noexcept override { return inner_->state_code(); }
  const char* state_name() const noexcept override { return inner_->state_name(); }
  std::int64_t phase_correction_ns() const noexcept override { return inner_->phase_correction_ns(); }
  TransportCounters counters() const noexcept override { return inner_->counters(); }
  void stop() noexcept override { inner_->stop(); }
  void report(nlohmann::json& report) const override { inner_->report(report); }

 protected:
  Transport& inner() noexcept { return *inner_; }
  const Transport& inner() const noexcept { return *inner_; }

 private:
  std::unique_ptr<Transport> inner_;
};

}  // namespace generic

using ForwardingTransport = generic::ForwardingTransport<7>;

}  // namespace loop
