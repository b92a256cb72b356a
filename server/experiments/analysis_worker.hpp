#pragma once

// The intent analyses of GET /api/studies/{id}/analyses, computed off the
// io thread. One io thread runs every session, timer and connection of the
// server, and a study's analyses take seconds (analysis_report.hpp): run
// there, they would stall every operator's session each time a study page
// asks for them — which it does after every trial. One worker thread with a
// database connection of its own takes the requests in turn, keeps each
// trial's analysis (TrialAnalysisCache) so that asking again after a trial
// analyses only what is new, and hands each answer back to the io thread
// through its executor.

#include <atomic>
#include <boost/asio/any_io_executor.hpp>
#include <condition_variable>
#include <cstdint>
#include <deque>
#include <functional>
#include <mutex>
#include <string>
#include <thread>

#include "server/experiments/analysis_filter.hpp"
#include "server/experiments/study_analysis.hpp"
#include "server/storage/database.hpp"

namespace leadtime::server::experiments {

class AnalysisWorker {
 public:
  // Requests waiting or being computed at once; more are refused until one ends.
  static constexpr std::size_t queue_limit = 8;

  struct Answer {
    std::string text;   // analyses_answer's JSON, serialized on the worker (megabytes for a large study)
    std::string error;  // why the analyses could not be computed; text is empty then
  };
  using Done = std::function<void(Answer)>;
  // What the thread computes for a request, as JSON text; what it throws is
  // the answer's error.
  using Compute = std::function<std::string(storage::Database&, const AnalysisRequest&, TrialAnalysisCache&)>;

  // Starts the thread, which opens its own connection to the database file
  // `db_path` (the server's, which exists by then): no such file, or a
  // failure to open it, is every answer's error. It computes analyses_answer
  // with `params`, or `compute` (a test's).
  AnalysisWorker(boost::asio::any_io_executor io, std::string db_path, AnalysisParams params = {});
  AnalysisWorker(boost::asio::any_io_executor io, std::string db_path, Compute compute);
  // Finishes the request being computed (its answer is posted), drops the
  // waiting ones without calling them, and joins the thread.
  ~AnalysisWorker();
  AnalysisWorker(const AnalysisWorker&) = delete;
  AnalysisWorker& operator=(const AnalysisWorker&) = delete;

  // From the io thread: queues the request; `done` runs on the io thread
  // with its answer. False, and `done` never called, when queue_limit
  // requests are waiting or being computed.
  [[nodiscard]] bool submit(AnalysisRequest request, Done done);

  [[nodiscard]] std::uint64_t answered() const noexcept { return answered_.load(); }
  // Trials taken from the cache, and analysed, over all answers.
  [[nodiscard]] std::uint64_t trials_reused() const noexcept { return reused_.load(); }
  [[nodiscard]] std::uint64_t trials_analysed() const noexcept { return analysed_.load(); }

 private:
  struct Job {
    AnalysisRequest request;
    Done done;
  };
  void run();

  boost::asio::any_io_executor io_;
  std::string db_path_;
  Compute compute_;
  std::mutex mutex_;
  std::condition_variable wake_;
  std::deque<Job> jobs_;     // guarded by mutex_
  std::size_t in_hand_ = 0;  // waiting + being computed; guarded by mutex_
  bool stopping_ = false;    // guarded by mutex_
  std::atomic<std::uint64_t> answered_{0};
  std::atomic<std::uint64_t> reused_{0};
  std::atomic<std::uint64_t> analysed_{0};
  std::thread thread_;  // last: starts once the rest exists
};

}  // namespace leadtime::server::experiments
