#pragma once
// The world's transport over Fast DDS: the topics of docs/runtime.md with the QoS of
// sextant/dds/qos.h, samples converted (and their shape checked) by sextant/dds/convert.h.

#include <memory>
#include <string>

#include "sextant/dds/participant.h"
#include "sextant/world/transport.h"

namespace sextant::world {

class DdsWorldTransport : public WorldTransport {
 public:
  /// Creates the participant (id dds::kWorldParticipantId) and every endpoint, readers first
  /// so that no early status or command is missed. `events` hears from then on; it must
  /// outlive this transport.
  DdsWorldTransport(const Scenario& scenario, const dds::ParticipantOptions& participant,
                    std::uint64_t run, WorldEvents& events);
  ~DdsWorldTransport() override;

  void publish_specs(const std::vector<AgentSpec>& specs, std::uint64_t run, Mode mode) override;
  void prepare_sensing(int agent, long step, int stage, double t,
                       const std::vector<NeighbourMeasurement>& measurements,
                       const Eigen::MatrixXd& compass) override;
  bool send_sensing(int agent) override;
  void publish_telemetry(const WorldState& state, long step, long steps, double t,
                         double bearing_error, double sync_error, bool finished) override;
  bool sensing_matched(int agent) const override;
  int command_writers() const override;
  int domain() const override;
  void set_sample_tap(SampleTap* tap) override;

 private:
  struct Endpoints;
  std::unique_ptr<Endpoints> endpoints_;
};

}  // namespace sextant::world
