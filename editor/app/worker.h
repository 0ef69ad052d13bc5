// Long operations off the UI thread (issue #16): load, relax (full or hierarchical), a check of
// a large assembly, and later repair and the penetration fix. A job only computes: it reads a
// document or model the UI thread does not change while it runs, and returns an edit::Edit (or
// another result); the frame loop applies the edit through the Document once the job finished
// (Worker::poll). So cancelling, or an error, never leaves the model half-changed: nothing is
// applied until a job completes, and a cancelled job's result is dropped.
//
// Threading contract: while busy(), the editor refuses every edit of the document the job reads
// (Editor::editing_blocked says so in the status) and never destroys it; the job may read the
// document's model and the derived data the starter prepared (topology, features, surface) on
// the UI thread before start(). A job must not call the non-const Document methods that refresh
// derived data (they would race with the UI thread's reads).
//
// Adding a job (repair, the penetration fix): prepare on the UI thread what the operation needs
// from the document (Document::topology(), features(), ...: the non-const refreshes), then
//   worker.start("fix penetrations", [doc = &doc, ...](JobContext& ctx) {
//     JobOutcome o;                    // compute from *doc (const), poll ctx.cancelled(),
//     o.edit = ...;                    // ctx.set_progress(f, "text"); return the edit
//     return o;
//   }, [](JobOutcome& o) { ... });     // on the UI thread after the edit was applied (or not)
// relax_job below is the model.
//
// Progress is a fraction 0..1 and a text, set by the job (JobContext::set_progress) and read by
// the UI each frame; cancel is an atomic flag the job polls, shaped like relax::RelaxControl so
// relax() and friends take it directly (JobContext::relax_control).
#pragma once

#include <any>
#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <functional>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <thread>

#include "core/base/result.h"
#include "core/edit/document.h"
#include "core/edit/edit.h"
#include "core/quality/criteria.h"
#include "core/relax/relax.h"

namespace mw::editor {

// What a job hands back.
struct JobOutcome {
  enum class State : std::uint8_t { kDone, kCancelled, kFailed };
  State state = State::kDone;
  // Applied through the document by Worker::poll when the job is kDone (may be absent: a
  // check or a load has no edit).
  std::optional<edit::Edit> edit;
  std::string message;  // for the status line: what was done, why it failed
  std::any result;      // anything else (a loaded document, a report, relax statistics)
  // Filled by poll(): whether the edit reached the document, and its report or error.
  bool applied = false;
  std::string apply_error;
};

// The job's side: progress, and whether it was asked to stop.
class JobContext {
 public:
  // fraction is clamped to 0..1 (NaN reads 0).
  void set_progress(double fraction, std::string text = {});
  bool cancelled() const { return cancel_.load(std::memory_order_relaxed); }
  const std::atomic<bool>* cancel_flag() const { return &cancel_; }
  // relax()'s hooks: the flag above, and progress from the iteration count against
  // `max_iterations` and, for the full method, the largest move against `tolerance` (converging
  // geometrically: log(first / now) over log(first / tolerance)), whichever is further.
  relax::RelaxControl relax_control(int max_iterations, double tolerance);

 private:
  friend class Worker;
  std::atomic<bool> cancel_{false};
  mutable std::mutex mutex_;
  double fraction_ = 0;
  std::string text_;
};

// The UI's view of the running job.
struct JobProgress {
  std::string name;  // "relax (hierarchical)", "load rail.k"
  double fraction = 0;
  std::string text;
  bool cancelling = false;
  double seconds = 0;  // since start
};

class Worker {
 public:
  using Function = std::function<JobOutcome(JobContext&)>;
  // Runs on the UI thread after poll() applied the edit (or not): status, colour maps, ...
  using Finished = std::function<void(JobOutcome&)>;

  Worker() = default;
  Worker(const Worker&) = delete;
  Worker& operator=(const Worker&) = delete;
  ~Worker();  // cancels a running job and waits for it

  // Starts `job` on the worker thread. Refused (false) while another job runs or its outcome
  // has not been taken by poll(). `reads_document`: the job reads the edited document, so edits
  // wait for it (blocks_edits); false for a job on copies of its own (a colour map).
  bool start(std::string name, Function job, Finished finished = {}, bool reads_document = true);
  // A job runs, or finished and awaits poll().
  bool busy() const { return busy_.load(std::memory_order_acquire); }
  bool blocks_edits() const { return busy() && reads_document_; }
  // Asks the running job to stop (it ends at its next check; the outcome is kCancelled, also
  // when the job had already finished but poll() had not applied it yet).
  void cancel();
  std::optional<JobProgress> progress() const;
  // On the UI thread, once per frame: when the job finished, applies its edit through `doc`
  // (null: not applied; a kDone job with an edit then reports apply_error) with apply_step,
  // calls `finished`, and returns the outcome. nullopt while running or idle.
  std::optional<JobOutcome> poll(edit::Document* doc);
  // Blocks until the running job finished (it still awaits poll()); tests and --actions wait-idle.
  void wait() const;

 private:
  void join();

  std::thread thread_;
  std::atomic<bool> busy_{false};
  std::unique_ptr<JobContext> context_;
  std::string name_;
  bool reads_document_ = true;
  Finished finished_;
  std::chrono::steady_clock::time_point started_;
  mutable std::mutex mutex_;
  mutable std::condition_variable done_cv_;
  bool done_ = false;
  std::optional<JobOutcome> outcome_;  // set by the thread under mutex_
};

// --- Jobs

// Relaxation of `doc` with `params` as a job: equals edit::relax_edit(doc, params) (the same
// relax() call over the document's topology and, when params.features equal the document's
// and it keeps its original surface, its features and surface), computed off the UI thread.
// Prepares the derived data here, on the calling (UI) thread; the returned function reads
// only. `params.movable` is copied into the job (the span need not outlive this call);
// params.criteria must outlive the job. The outcome's result holds the relax::RelaxStats; a
// run stopped by cancel is kCancelled with no edit.
Worker::Function relax_job(edit::Document& doc, const relax::RelaxParams& params);

// Opens a deck off the UI thread: the outcome's result holds a std::shared_ptr<edit::Document>
// (reading cannot be interrupted: a cancel drops the document when the read ends).
Worker::Function load_job(std::string path);

// A full quality check of `model` with `criteria` (copied) over `topology` (prepared on the UI
// thread; both must stay unchanged while the job runs): the outcome's result holds a
// std::shared_ptr<quality::QualityEvaluator>. For large assemblies, where a full evaluation
// takes long enough to be felt.
Worker::Function check_job(const Model& model, const Topology& topology, quality::Criteria criteria);

}  // namespace mw::editor
