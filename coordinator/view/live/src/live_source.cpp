#include "sextant/view/live_source.h"

#include <sextant/msg/telemetryPubSubTypes.h>
#include <spdlog/spdlog.h>

#include <array>
#include <chrono>
#include <deque>
#include <cmath>
#include <fstream>

#include "sextant/dds/endpoints.h"
#include "sextant/dds/qos.h"
#include "sextant/dds/topics.h"
#include "sextant/model/record.h"
#include "sextant/rigidity/rigidity.h"

namespace sextant::view {

namespace {

std::uint64_t source_time_ns(const eprosima::fastdds::dds::SampleInfo& info) {
  const auto& t = info.source_timestamp;
  if (t.seconds() < 0) return record::wall_clock_ns();
  return static_cast<std::uint64_t>(t.seconds()) * 1000000000ull + t.nanosec();
}

bool finite_pose(const msg::Pose& pose) {
  for (const double x : pose.p_W()) {
    if (!std::isfinite(x)) return false;
  }
  for (const double x : pose.q_W_B()) {
    if (!std::isfinite(x)) return false;
  }
  return true;
}

}  // namespace

struct LiveSource::Impl {
  ViewServer& server;
  LiveOptions options;
  ServerSink sink;
  std::mutex mutex;  // RunChannels is used by the DDS listener and the events thread
  std::unique_ptr<record::RunChannels> channels;
  bool have_origin = false;
  Eigen::Vector3d centroid0 = Eigen::Vector3d::Zero();
  double scale0 = 0.0;
  bool refused_said = false;
  // The last rows' (step, log time, the world's publish time) for GET /api/live.
  std::deque<std::array<std::uint64_t, 3>> published;

  std::atomic<bool> stop{false};
  std::thread events;
  std::unique_ptr<dds::Participant> participant;
  std::unique_ptr<dds::TopicReader<msg::Telemetry, msg::TelemetryPubSubType>> telemetry;

  Impl(ViewServer& s, LiveOptions o) : server(s), options(std::move(o)), sink(s) {}

  void make_channels(record::RunInfo run) {
    nlohmann::json metadata = nlohmann::json::object();
    for (const auto& [key, value] : record::run_metadata(run)) metadata[key] = value;
    metadata["source"] = "live";
    metadata["domain"] = std::to_string(options.participant.domain);
    server.set_metadata(metadata);
    channels = std::make_unique<record::RunChannels>(sink, std::move(run));
  }

  /// A row of the channels from a telemetry sample; false (nothing made) when it is not a
  /// state of this run: another number of agents, agent ids not 0..n-1 in order, non-finite.
  bool row_of(const msg::Telemetry& t, record::Row& row) {
    const int n = static_cast<int>(t.poses().size());
    if (n == 0 || (channels && n != channels->run().agents)) return false;
    row.step = static_cast<long>(t.step());
    row.t = t.t();
    row.p_W.resize(3, n);
    row.q_W_B.resize(4, n);
    for (int i = 0; i < n; ++i) {
      const msg::Pose& pose = t.poses()[i];
      if (pose.agent() != i || !finite_pose(pose)) return false;
      row.p_W.col(i) << pose.p_W()[0], pose.p_W()[1], pose.p_W()[2];
      row.q_W_B.col(i) << pose.q_W_B()[0], pose.q_W_B()[1], pose.q_W_B()[2], pose.q_W_B()[3];
    }
    if (!std::isfinite(row.t) || !std::isfinite(t.bearing_error()) ||
        !std::isfinite(t.sync_error())) {
      return false;
    }
    row.bearing_error = t.bearing_error();
    row.sync_error = t.sync_error();
    row.centroid_W = centroid(row.p_W);
    row.scale = scale(row.p_W);
    if (!have_origin) {  // drifts from the first state seen (step 0 when joined from the start)
      have_origin = true;
      centroid0 = row.centroid_W;
      scale0 = row.scale;
    }
    row.centroid_drift = (row.centroid_W - centroid0).norm();
    row.scale_drift = std::abs(row.scale - scale0);
    row.min_distance = min_pairwise_distance(row.p_W);
    return true;
  }

  void follow_events(std::atomic<bool>& finished) {
    std::ifstream in;
    std::string pending;
    int quiet_polls_after_finish = 0;
    while (!stop) {
      if (!in.is_open()) {
        in.open(options.events_path);
        if (!in.is_open()) {
          std::this_thread::sleep_for(std::chrono::milliseconds(100));
          continue;
        }
      }
      bool any = false;
      for (char c; in.get(c);) {
        if (c != '\n') {
          pending.push_back(c);
          continue;
        }
        any = true;
        nlohmann::json line;
        try {
          line = nlohmann::json::parse(pending);
        } catch (const nlohmann::json::exception&) {
          line = nullptr;
        }
        pending.clear();
        if (!line.is_object()) continue;
        const double t = line.contains("t") && line["t"].is_number() ? line["t"].get<double>() : 0.0;
        std::lock_guard<std::mutex> lock(mutex);
        if (channels) channels->event(line, t, record::wall_clock_ns());
      }
      in.clear();  // at the end of what is written so far: wait for more
      if (finished && !any && ++quiet_polls_after_finish > 20) break;
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
    }
  }
};

LiveSource::LiveSource(ViewServer& server, LiveOptions options)
    : impl_(std::make_unique<Impl>(server, std::move(options))) {
  Impl& s = *impl_;
  if (s.options.run) s.make_channels(*s.options.run);
  s.participant = std::make_unique<dds::Participant>(s.options.participant);
  s.telemetry = std::make_unique<dds::TopicReader<msg::Telemetry, msg::TelemetryPubSubType>>(
      *s.participant, dds::kTelemetryTopic, dds::observer_reader_qos(),
      [this](const msg::Telemetry& t, const eprosima::fastdds::dds::SampleInfo& info) {
        Impl& impl = *impl_;
        const std::uint64_t published = source_time_ns(info);
        std::lock_guard<std::mutex> lock(impl.mutex);
        if (!impl.channels) {
          record::RunInfo run;
          run.scenario = t.scenario();
          run.mode = t.mode();
          run.agents = static_cast<int>(t.poses().size());
          run.steps = static_cast<long>(t.steps());
          run.target = Eigen::Matrix3Xd::Zero(3, 0);
          bool flat = true;
          for (const msg::Pose& pose : t.poses()) flat = flat && pose.p_W()[2] == 0.0;
          run.dimension = flat ? 2 : 3;
          if (run.agents > 0) impl.make_channels(std::move(run));
        }
        record::Row row;
        if (!impl.channels || !impl.row_of(t, row)) {
          ++refused_;
          if (!impl.refused_said) {
            impl.refused_said = true;
            spdlog::warn("view: a telemetry sample that is not a state of this run (step {}, {} "
                         "poses): not shown",
                         t.step(), t.poses().size());
          }
          return;
        }
        impl.channels->row(row, published);
        impl.published.push_back({static_cast<std::uint64_t>(row.step),
                                  record::log_time_ns(row.t), published});
        if (impl.published.size() > 4096) impl.published.pop_front();
        ++rows_;
        if (t.finished()) finished_ = true;
      });
  if (!s.options.events_path.empty()) {
    s.events = std::thread([this] { impl_->follow_events(finished_); });
  }
}

nlohmann::json LiveSource::recent() const {
  std::lock_guard<std::mutex> lock(impl_->mutex);
  nlohmann::json rows = nlohmann::json::array();
  for (const auto& [step, log, publish] : impl_->published) rows.push_back({step, log, publish});
  return {{"source", "live"}, {"rows", rows_.load()}, {"refused", refused_.load()},
          {"finished", finished_.load()}, {"published", rows}};
}

LiveView::LiveView(ServerOptions server, LiveOptions live)
    : server_(std::move(server), {}), source_(server_, std::move(live)) {
  server_.set_live_info([this] { return source_.recent(); });
  server_.start();
}

LiveSource::~LiveSource() {
  impl_->stop = true;
  if (impl_->events.joinable()) impl_->events.join();
  impl_->telemetry.reset();
  impl_->participant.reset();
}

}  // namespace sextant::view
