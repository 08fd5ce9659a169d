#include "catenary/service/predictor.h"

namespace catenary::service {

void InlinePredictor::submit(PredictionRequest request) { done_ = predict(request); }

std::optional<PredictionResult> InlinePredictor::take() {
  std::optional<PredictionResult> out;
  out.swap(done_);
  return out;
}

BackgroundPredictor::BackgroundPredictor() : thread_([this] { run(); }) {}

BackgroundPredictor::~BackgroundPredictor() {
  {
    std::lock_guard lock(mutex_);
    stop_ = true;
    pending_.reset();
  }
  wake_.notify_all();
  thread_.join();
}

void BackgroundPredictor::submit(PredictionRequest request) {
  {
    std::lock_guard lock(mutex_);
    pending_ = std::move(request);  // replaces a request not yet started
  }
  wake_.notify_all();
}

std::optional<PredictionResult> BackgroundPredictor::take() {
  std::lock_guard lock(mutex_);
  std::optional<PredictionResult> out;
  out.swap(done_);
  return out;
}

bool BackgroundPredictor::busy() const {
  std::lock_guard lock(mutex_);
  return running_ || pending_.has_value();
}

std::uint64_t BackgroundPredictor::completed() const {
  std::lock_guard lock(mutex_);
  return completed_;
}

void BackgroundPredictor::run() {
  std::unique_lock lock(mutex_);
  for (;;) {
    wake_.wait(lock, [this] { return stop_ || pending_.has_value(); });
    if (stop_) return;
    PredictionRequest request = std::move(*pending_);
    pending_.reset();
    running_ = true;
    lock.unlock();
    PredictionResult result = predict(request);
    lock.lock();
    running_ = false;
    done_ = std::move(result);
    ++completed_;
  }
}

}  // namespace catenary::service
