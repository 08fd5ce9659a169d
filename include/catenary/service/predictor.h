// Where predictions run. The monitor submits the latest state and takes finished results;
// a request not yet started is replaced by a newer one, so nothing queues up behind a slow
// model. Live: a worker thread (never blocks ingestion). Replay: inline, so that the same log
// gives the same output every time.
#pragma once

#include <condition_variable>
#include <mutex>
#include <optional>
#include <thread>

#include "catenary/service/prediction.h"

namespace catenary::service {

class Predictor {
 public:
  virtual ~Predictor() = default;
  virtual void submit(PredictionRequest request) = 0;
  // The newest finished result not yet taken.
  virtual std::optional<PredictionResult> take() = 0;
  // A request is waiting or running.
  virtual bool busy() const = 0;
};

class InlinePredictor final : public Predictor {
 public:
  void submit(PredictionRequest request) override;
  std::optional<PredictionResult> take() override;
  bool busy() const override { return false; }

 private:
  std::optional<PredictionResult> done_;
};

class BackgroundPredictor final : public Predictor {
 public:
  BackgroundPredictor();
  ~BackgroundPredictor() override;  // finishes the run under way (bounded by one prediction)
  BackgroundPredictor(const BackgroundPredictor&) = delete;
  BackgroundPredictor& operator=(const BackgroundPredictor&) = delete;

  void submit(PredictionRequest request) override;
  std::optional<PredictionResult> take() override;
  bool busy() const override;
  // Predictions finished, for the watchdog and status.
  std::uint64_t completed() const;

 private:
  void run();
  mutable std::mutex mutex_;
  std::condition_variable wake_;
  std::optional<PredictionRequest> pending_;
  std::optional<PredictionResult> done_;
  bool running_ = false;
  bool stop_ = false;
  std::uint64_t completed_ = 0;
  std::thread thread_;  // last: started after the members it uses
};

}  // namespace catenary::service
