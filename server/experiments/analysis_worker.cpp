#include "server/experiments/analysis_worker.hpp"

#include <boost/asio/post.hpp>
#include <exception>
#include <filesystem>
#include <memory>
#include <optional>

#include "server/experiments/analysis_report.hpp"
#include "server/storage/database.hpp"

namespace leadtime::server::experiments {

namespace {

AnalysisWorker::Compute analyses_of(AnalysisParams params) {
  validate(params);
  return [params = std::move(params)](storage::Database& db, const AnalysisRequest& request, TrialAnalysisCache& cache) {
    // Bytes a client sent (a subject code in the filter) need not be UTF-8: replaced, not thrown on.
    return analyses_answer(db, request, params, &cache).dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
  };
}

}  // namespace

AnalysisWorker::AnalysisWorker(boost::asio::any_io_executor io, std::string db_path, AnalysisParams params)
    : AnalysisWorker(std::move(io), std::move(db_path), analyses_of(std::move(params))) {}

AnalysisWorker::AnalysisWorker(boost::asio::any_io_executor io, std::string db_path, Compute compute)
    : io_(std::move(io)), db_path_(std::move(db_path)), compute_(std::move(compute)) {
  thread_ = std::thread([this] { run(); });
}

AnalysisWorker::~AnalysisWorker() {
  {
    const std::lock_guard lock(mutex_);
    stopping_ = true;
    jobs_.clear();
  }
  wake_.notify_all();
  thread_.join();
}

bool AnalysisWorker::submit(AnalysisRequest request, Done done) {
  {
    const std::lock_guard lock(mutex_);
    if (stopping_ || in_hand_ >= queue_limit) return false;
    ++in_hand_;
    jobs_.push_back(Job{std::move(request), std::move(done)});
  }
  wake_.notify_one();
  return true;
}

void AnalysisWorker::run() {
  std::unique_ptr<storage::Database> db;
  std::string open_error;
  std::error_code ec;
  if (!std::filesystem::is_regular_file(db_path_, ec)) {
    open_error = "there is no database file '" + db_path_ + "'";  // and the worker makes none
  } else {
    try {
      db = std::make_unique<storage::Database>(db_path_, storage::Database::Threading::one_thread);
    } catch (const std::exception& e) {
      open_error = e.what();
    }
  }
  TrialAnalysisCache cache;
  for (;;) {
    std::optional<Job> job;
    {
      std::unique_lock lock(mutex_);
      wake_.wait(lock, [this] { return stopping_ || !jobs_.empty(); });
      if (stopping_) return;
      job.emplace(std::move(jobs_.front()));
      jobs_.pop_front();
    }
    Answer answer;
    if (db == nullptr) {
      answer.error = "the analyses cannot read the database: " + open_error;
    } else {
      const std::uint64_t hits = cache.hits();
      const std::uint64_t misses = cache.misses();
      try {
        answer.text = compute_(*db, job->request, cache);
      } catch (const std::exception& e) {
        answer.error = e.what();
      }
      reused_ += cache.hits() - hits;
      analysed_ += cache.misses() - misses;
    }
    {
      const std::lock_guard lock(mutex_);
      --in_hand_;
    }
    ++answered_;
    boost::asio::post(io_,
                      [done = std::move(job->done), answer = std::move(answer)]() mutable { done(std::move(answer)); });
  }
}

}  // namespace leadtime::server::experiments
