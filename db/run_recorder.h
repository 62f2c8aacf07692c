#pragma once
// Records a live run without making the tracker wait on the disk: add() queues a frame (and its
// events) in memory and returns; a background thread owning its own connection commits the
// queue in one transaction every `flush_interval_ms` or every `batch_frames` frames.
// Errors are not swallowed: once a commit fails, the next add()/flush()/close() returns that
// error (naming the file and the frames lost), and nothing more is written.

#include <condition_variable>
#include <cstdint>
#include <deque>
#include <functional>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "db/records.h"
#include "db/store.h"
#include "engine/core/expected.h"

namespace pm::db {

struct RecorderOptions {
  int flush_interval_ms = 100;   // a commit at least this often while frames are queued
  size_t batch_frames = 64;      // ... or as soon as this many frames are queued
  size_t max_queued_frames = 100000;  // add() waits beyond this (memory bound, ~1 h at 30 Hz)
  // Called on the writer thread after each successful commit with the frame indices committed.
  std::function<void(const std::vector<int64_t>& committed)> on_commit;
  StoreOptions store;  // of the recorder's own connection (busy timeout, user)
};

class RunRecorder {
 public:
  // Opens a second connection on `store_dir` for run `run_id` (which must exist).
  static Expected<std::unique_ptr<RunRecorder>> open(const std::string& store_dir, int64_t run_id,
                                                     RecorderOptions options = {});
  ~RunRecorder();  // close(), ignoring its result: call close() to see errors
  RunRecorder(const RunRecorder&) = delete;
  RunRecorder& operator=(const RunRecorder&) = delete;

  // Queues one frame and its events; run_id fields are set to this recorder's run.
  Status add(FrameRecord frame, std::vector<EventRecord> events = {});
  // Waits until everything queued so far is committed.
  Status flush();
  // flush() and stop the writer thread; further add() calls fail.
  Status close();

  int64_t runId() const { return run_id_; }
  int64_t committedFrames() const;

 private:
  RunRecorder() = default;
  void writerLoop();

  struct Item {
    FrameRecord frame;
    std::vector<EventRecord> events;
  };

  std::optional<Store> store_;
  int64_t run_id_ = 0;
  RecorderOptions options_;

  mutable std::mutex mu_;
  std::condition_variable wake_writer_, wake_callers_;
  std::deque<Item> queue_;
  uint64_t queued_total_ = 0, committed_total_ = 0;
  bool flush_requested_ = false, stopping_ = false, closed_ = false;
  std::optional<Error> failure_;
  std::thread writer_;
};

}  // namespace pm::db
