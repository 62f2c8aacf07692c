#include "db/run_recorder.h"

#include <chrono>

namespace pm::db {

Expected<std::unique_ptr<RunRecorder>> RunRecorder::open(const std::string& store_dir, int64_t run_id,
                                                         RecorderOptions options) {
  auto store = Store::open(store_dir, OpenMode::ReadWrite, options.store);
  if (!store) return store.error();
  if (auto r = store->run(run_id); !r) return makeError("recording: " + r.message());
  if (options.batch_frames == 0) options.batch_frames = 1;
  std::unique_ptr<RunRecorder> rec(new RunRecorder());
  rec->store_.emplace(std::move(*store));
  rec->run_id_ = run_id;
  rec->options_ = std::move(options);
  rec->writer_ = std::thread([r = rec.get()] { r->writerLoop(); });
  return rec;
}

RunRecorder::~RunRecorder() { (void)close(); }

Status RunRecorder::add(FrameRecord frame, std::vector<EventRecord> events) {
  std::unique_lock lk(mu_);
  if (failure_) return *failure_;
  if (closed_ || stopping_) return makeError("run " + std::to_string(run_id_) + ": the recorder is closed");
  wake_callers_.wait(lk, [&] { return queue_.size() < options_.max_queued_frames || failure_.has_value(); });
  if (failure_) return *failure_;
  frame.run_id = run_id_;
  for (auto& e : events) {
    e.run_id = run_id_;
    if (!e.frame_index) e.frame_index = frame.index;
  }
  queue_.push_back({std::move(frame), std::move(events)});
  ++queued_total_;
  if (queue_.size() >= options_.batch_frames) wake_writer_.notify_one();
  return {};
}

Status RunRecorder::flush() {
  std::unique_lock lk(mu_);
  const uint64_t target = queued_total_;
  flush_requested_ = true;
  wake_writer_.notify_one();
  wake_callers_.wait(lk, [&] { return committed_total_ >= target || failure_.has_value(); });
  if (failure_) return *failure_;
  return {};
}

Status RunRecorder::close() {
  if (!writer_.joinable()) {
    std::lock_guard lk(mu_);
    if (failure_) return *failure_;
    return {};
  }
  Status s = flush();
  {
    std::lock_guard lk(mu_);
    stopping_ = true;
    closed_ = true;
  }
  wake_writer_.notify_one();
  writer_.join();
  return s;
}

int64_t RunRecorder::committedFrames() const {
  std::lock_guard lk(mu_);
  return static_cast<int64_t>(committed_total_);
}

void RunRecorder::writerLoop() {
  const auto interval = std::chrono::milliseconds(options_.flush_interval_ms);
  std::unique_lock lk(mu_);
  for (;;) {
    wake_writer_.wait_for(lk, interval, [&] {
      return stopping_ || flush_requested_ || queue_.size() >= options_.batch_frames;
    });
    flush_requested_ = false;
    if (queue_.empty() || failure_) {
      queue_.clear();
      wake_callers_.notify_all();
      if (stopping_) return;
      continue;
    }
    std::deque<Item> batch;
    batch.swap(queue_);
    wake_callers_.notify_all();  // room in the queue again
    lk.unlock();

    std::vector<FrameRecord> frames;
    std::vector<EventRecord> events;
    std::vector<int64_t> indices;
    frames.reserve(batch.size());
    indices.reserve(batch.size());
    for (auto& it : batch) {
      indices.push_back(it.frame.index);
      frames.push_back(std::move(it.frame));
      for (auto& e : it.events) events.push_back(std::move(e));
    }
    Status s = store_->appendFrames(frames, events);
    if (s && options_.on_commit) options_.on_commit(indices);

    lk.lock();
    if (s) {
      committed_total_ += batch.size();
    } else {
      failure_ = makeError("recording run " + std::to_string(run_id_) + ": frames " +
                           std::to_string(indices.front()) + ".." + std::to_string(indices.back()) +
                           " were not stored (and none after them will be): " + s.message());
    }
    wake_callers_.notify_all();
  }
}

}  // namespace pm::db
