#pragma once
// Typed readers and writers over a Participant. A reader hands every valid sample to a
// callback on the middleware's receive thread (listener callbacks: the lowest latency here,
// about 80 us round trip on SHM vs about 130 us with waitsets; DESIGN.md).

#include <fastdds/dds/core/status/LivelinessChangedStatus.hpp>
#include <fastdds/dds/publisher/DataWriter.hpp>
#include <fastdds/dds/publisher/DataWriterListener.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/DataReaderListener.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>
#include <atomic>
#include <functional>
#include <string>
#include <utility>

#include "sextant/dds/participant.h"

namespace sextant::dds {

template <class Msg, class PubSubType>
class TopicWriter : private eprosima::fastdds::dds::DataWriterListener {
 public:
  TopicWriter(Participant& participant, const std::string& topic_name,
              const eprosima::fastdds::dds::DataWriterQos& qos)
      : participant_(participant) {
    writer_ = participant.publisher()->create_datawriter(
        participant.topic<PubSubType>(topic_name), qos, this,
        eprosima::fastdds::dds::StatusMask::publication_matched());
    if (writer_ == nullptr) throw DdsError("cannot create a writer on topic " + topic_name);
  }
  ~TopicWriter() override {
    writer_->set_listener(nullptr);
    participant_.publisher()->delete_datawriter(writer_);
  }
  TopicWriter(const TopicWriter&) = delete;
  TopicWriter& operator=(const TopicWriter&) = delete;

  /// False when the middleware refused the sample (logged by the caller).
  bool write(const Msg& message) { return writer_->write(const_cast<Msg*>(&message)); }
  /// Readers currently matched.
  int matched() const { return matched_.load(); }
  eprosima::fastdds::dds::DataWriter* get() const { return writer_; }

 private:
  void on_publication_matched(eprosima::fastdds::dds::DataWriter*,
                              const eprosima::fastdds::dds::PublicationMatchedStatus& info) override {
    matched_.store(info.current_count);
  }

  Participant& participant_;
  eprosima::fastdds::dds::DataWriter* writer_ = nullptr;
  std::atomic<int> matched_{0};
};

template <class Msg, class PubSubType>
class TopicReader : private eprosima::fastdds::dds::DataReaderListener {
 public:
  using OnSample = std::function<void(const Msg&, const eprosima::fastdds::dds::SampleInfo&)>;
  using OnLiveliness =
      std::function<void(const eprosima::fastdds::dds::LivelinessChangedStatus&)>;
  using OnMatched = std::function<void(int current_count)>;

  TopicReader(Participant& participant, const std::string& topic_name,
              const eprosima::fastdds::dds::DataReaderQos& qos, OnSample on_sample,
              OnLiveliness on_liveliness = {}, OnMatched on_matched = {})
      : participant_(participant),
        on_sample_(std::move(on_sample)),
        on_liveliness_(std::move(on_liveliness)),
        on_matched_(std::move(on_matched)) {
    reader_ = participant.subscriber()->create_datareader(
        participant.topic<PubSubType>(topic_name), qos, this,
        eprosima::fastdds::dds::StatusMask::data_available() <<
            eprosima::fastdds::dds::StatusMask::subscription_matched() <<
            eprosima::fastdds::dds::StatusMask::liveliness_changed());
    if (reader_ == nullptr) throw DdsError("cannot create a reader on topic " + topic_name);
  }
  ~TopicReader() override {
    reader_->set_listener(nullptr);
    participant_.subscriber()->delete_datareader(reader_);
  }
  TopicReader(const TopicReader&) = delete;
  TopicReader& operator=(const TopicReader&) = delete;

  /// Writers currently matched.
  int matched() const { return matched_.load(); }
  eprosima::fastdds::dds::DataReader* get() const { return reader_; }

 private:
  void on_data_available(eprosima::fastdds::dds::DataReader* reader) override {
    // One sample object per receive thread, reused: its sequences keep their storage, so that
    // taking a sample allocates nothing once they have grown. A listener reached again from
    // inside its own callback on the same thread (a write delivered within the process) takes
    // into a sample of its own instead.
    thread_local Msg reused;
    thread_local int depth = 0;
    struct Depth {
      explicit Depth(int& d) : d_(++d) {}
      ~Depth() { --d_; }
      int& d_;
    } inside(depth);
    Msg nested;
    Msg& sample = depth == 1 ? reused : nested;
    eprosima::fastdds::dds::SampleInfo info;
    while (reader->take_next_sample(&sample, &info) == ReturnCode_t::RETCODE_OK) {
      if (info.valid_data && on_sample_) on_sample_(sample, info);
    }
  }
  void on_subscription_matched(
      eprosima::fastdds::dds::DataReader*,
      const eprosima::fastdds::dds::SubscriptionMatchedStatus& info) override {
    matched_.store(info.current_count);
    if (on_matched_) on_matched_(info.current_count);
  }
  void on_liveliness_changed(eprosima::fastdds::dds::DataReader*,
                             const eprosima::fastdds::dds::LivelinessChangedStatus& status) override {
    if (on_liveliness_) on_liveliness_(status);
  }

  Participant& participant_;
  OnSample on_sample_;
  OnLiveliness on_liveliness_;
  OnMatched on_matched_;
  eprosima::fastdds::dds::DataReader* reader_ = nullptr;
  std::atomic<int> matched_{0};
};

}  // namespace sextant::dds
