#include "sextant/agent/controller.h"

namespace sextant::agent {

namespace {

class PaperController : public Controller {
 public:
  explicit PaperController(const AgentSpec& spec) : controller_(spec) {}
  Twist command(const SensingRound& round) override {
    return controller_.command(round.measurements, round.R_W_B);
  }
  void command_into(const SensingRound& round, Twist& twist) override {
    // The same doubles as command() (AgentController), with its intermediate values kept.
    controller_.command(round.measurements, round.R_W_B, workspace_, twist);
  }

 private:
  AgentController controller_;
  LawWorkspace workspace_;
};

}  // namespace

std::unique_ptr<Controller> paper_controller(const AgentSpec& spec) {
  return std::make_unique<PaperController>(spec);
}

}  // namespace sextant::agent
