// A learned per-sample classifier against the adaptive detector, leave one participant out, on the
// Andersson et al. (2017) development files: per-sample features in the manner of Zemblys et al.
// (2018)'s IRF (speeds over several windows, acceleration, dispersion, the distance between the
// windows before and after, a line's slope over long windows; speeds also relative to the
// recording's median) into a random forest (OpenCV ml::RTrees), trained on every other participant's
// files (both coders' labels) and measured on the held-out participant's, as evaluate.py measures a
// detector: fixation and pursuit kappa per file, mean over the files of a stimulus type. About 3
// minutes on two cores (13 forests of 60 trees).
//
// Usage: classifier_cv MAPPING DATA_DIR   (DATA_DIR holds dots/ and img/; prints a Markdown table)
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <map>
#include <opencv2/ml.hpp>
#include <random>
#include <set>
#include <string>
#include <vector>

#include "regard/fixations/agreement.h"
#include "regard/fixations/detect.h"
#include "regard/ingest/ingest.h"

namespace fs = std::filesystem;
namespace fx = regard::fixations;
using regard::Vec3f;

namespace {

constexpr int kFeatures = 15;

struct File {
  std::string path, kind, participant;
  regard::Recording recording;
  std::vector<fx::SampleClass> coder;
  std::vector<float> features;  // kFeatures per sample; NaN rows for invalid samples
};

double Angle(const Vec3f& a, const Vec3f& b) {
  return regard::RadToDeg(std::atan2(glm::length(glm::cross(a, b)), glm::dot(a, b)));
}

// Features of every sample (windows in ms, so that they mean the same at any rate).
void Featurize(const fx::GazeAngles& a, std::vector<float>* out) {
  const std::size_t n = a.size();
  out->assign(n * kFeatures, std::nanf(""));
  auto index_at = [&](std::size_t i, double ms) {  // the sample nearest to t_i + ms, same run of valid
    const auto target = a.time[i] + static_cast<regard::Duration>(ms * 1e6);
    std::size_t k = i;
    if (ms < 0) {
      while (k > 0 && a.valid(k - 1) && a.time[k - 1] >= target) --k;
    } else {
      while (k + 1 < n && a.valid(k + 1) && a.time[k + 1] <= target) ++k;
    }
    return k;
  };
  std::vector<float> speed2(n, 0);
  for (std::size_t i = 0; i < n; ++i) {
    if (!a.valid(i)) continue;
    float* f = out->data() + i * kFeatures;
    int j = 0;
    for (double ms : {2.0, 4.0, 8.0, 16.0, 32.0}) {  // speeds over ±ms
      const std::size_t lo = index_at(i, -ms), hi = index_at(i, ms);
      const double dt = 1e-9 * static_cast<double>(a.time[hi] - a.time[lo]);
      f[j++] = dt > 0 ? static_cast<float>(Angle(a.direction[lo], a.direction[hi]) / dt) : 0.0f;
    }
    speed2[i] = f[1];
    for (double ms : {10.0, 24.0, 50.0}) {  // dispersion: the largest angle from the window's mean
      const std::size_t lo = index_at(i, -ms), hi = index_at(i, ms);
      glm::dvec3 sum(0.0);
      for (std::size_t k = lo; k <= hi; ++k) sum += glm::dvec3(a.direction[k]);
      const Vec3f mean(glm::normalize(sum));
      double worst = 0;
      for (std::size_t k = lo; k <= hi; ++k) worst = std::max(worst, Angle(a.direction[k], mean));
      f[j++] = static_cast<float>(worst);
    }
    {  // the distance between the means of the 25 ms before and after
      const std::size_t lo = index_at(i, -25), hi = index_at(i, 25);
      glm::dvec3 before(0.0), after(0.0);
      for (std::size_t k = lo; k < i; ++k) before += glm::dvec3(a.direction[k]);
      for (std::size_t k = i + 1; k <= hi; ++k) after += glm::dvec3(a.direction[k]);
      f[j++] = lo < i && hi > i
                   ? static_cast<float>(Angle(Vec3f(glm::normalize(before)), Vec3f(glm::normalize(after))))
                   : 0.0f;
    }
    for (double ms : {100.0, 200.0}) {  // slow speed: angle between the ends of a long window
      const std::size_t lo = index_at(i, -ms), hi = index_at(i, ms);
      const double dt = 1e-9 * static_cast<double>(a.time[hi] - a.time[lo]);
      f[j++] = dt > 0 ? static_cast<float>(Angle(a.direction[lo], a.direction[hi]) / dt) : 0.0f;
    }
  }
  // Acceleration (the change of the ±4 ms speed) and two speeds relative to the recording's median.
  std::vector<float> valid_speeds;
  for (std::size_t i = 0; i < n; ++i)
    if (a.valid(i)) valid_speeds.push_back(speed2[i]);
  float median = 1;
  if (!valid_speeds.empty()) {
    std::nth_element(valid_speeds.begin(), valid_speeds.begin() + valid_speeds.size() / 2,
                     valid_speeds.end());
    median = std::max(1e-3f, valid_speeds[valid_speeds.size() / 2]);
  }
  for (std::size_t i = 1; i + 1 < n; ++i) {
    if (!a.valid(i)) continue;
    float* f = out->data() + i * kFeatures;
    f[11] = std::abs(speed2[i + 1] - speed2[i - 1]);
    f[12] = f[1] / median;
    f[13] = f[3] / median;
    f[14] = f[10] / median;  // the 200 ms slow speed, relative
  }
}

int ClassIndex(fx::SampleClass c) {
  switch (c) {
    case fx::SampleClass::kFixation:
      return 0;
    case fx::SampleClass::kSaccade:
      return 1;
    case fx::SampleClass::kPso:
      return 2;
    case fx::SampleClass::kPursuit:
      return 3;
    default:
      return -1;
  }
}

fx::SampleClass ClassOf(int k) {
  const fx::SampleClass c[] = {fx::SampleClass::kFixation, fx::SampleClass::kSaccade, fx::SampleClass::kPso,
                               fx::SampleClass::kPursuit};
  return c[k];
}

// Post-processing of the per-sample predictions: each sample takes the most frequent class of the
// samples within `half` of it (a forest's labels flicker at a class's borders).
std::vector<fx::SampleClass> ModeFiltered(const std::vector<fx::SampleClass>& in, std::size_t half) {
  std::vector<fx::SampleClass> out = in;
  for (std::size_t i = 0; i < in.size(); ++i) {
    if (in[i] == fx::SampleClass::kUnclassified) continue;
    int count[4] = {0, 0, 0, 0};
    for (std::size_t k = i >= half ? i - half : 0; k <= std::min(in.size() - 1, i + half); ++k)
      if (const int c = ClassIndex(in[k]); c >= 0) ++count[c];
    out[i] = ClassOf(static_cast<int>(std::max_element(count, count + 4) - count));
  }
  return out;
}

double MeanKappa(const std::vector<const File*>& files,
                 const std::vector<std::vector<fx::SampleClass>>& labels, fx::SampleClass c) {
  double sum = 0;
  int n = 0;
  for (std::size_t k = 0; k < files.size(); ++k) {
    const auto& ref = files[k]->coder;
    if (std::find(ref.begin(), ref.end(), c) == ref.end()) continue;
    const double kappa = fx::CohensKappa(ref, labels[k], c);
    if (std::isfinite(kappa)) sum += kappa, ++n;
  }
  return n ? sum / n : std::nan("");
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 3) {
    std::fprintf(stderr, "usage: classifier_cv MAPPING DATA_DIR\n");
    return 2;
  }
  regard::ingest::IngestOptions io;
  io.mapping_file = argv[1];
  std::vector<File> files;
  for (const char* kind : {"dots", "img"}) {
    std::vector<fs::path> paths;
    for (const auto& e : fs::directory_iterator(fs::path(argv[2]) / kind))
      if (e.path().extension() == ".tsv") paths.push_back(e.path());
    std::sort(paths.begin(), paths.end());
    for (const fs::path& p : paths) {
      File f;
      f.path = p.string();
      f.kind = kind;
      f.participant = p.filename().string().substr(0, p.filename().string().find('_'));
      auto rec = regard::ingest::ReadRecording(p, io);
      if (!rec.ok()) {
        std::fprintf(stderr, "classifier_cv: %s\n", rec.status().message().c_str());
        return 1;
      }
      f.recording = std::move(*rec);
      f.coder = fx::ClassesFromLabels(f.recording.labels[0], fx::AnderssonClasses());
      auto angles = fx::ComputeGazeAngles(f.recording);
      if (!angles.ok()) return 1;
      Featurize(*angles, &f.features);
      files.push_back(std::move(f));
    }
  }
  std::set<std::string> participants;
  for (const File& f : files) participants.insert(f.participant);
  std::map<std::string, std::vector<std::vector<fx::SampleClass>>> held;  // kind -> labels, file order
  std::map<std::string, std::vector<const File*>> held_files;
  std::mt19937 rng(1);
  for (const std::string& out : participants) {
    // Training rows: every labelled valid sample of the other participants, thinned to 40,000.
    std::vector<std::pair<const File*, std::size_t>> rows;
    for (const File& f : files) {
      if (f.participant == out) continue;
      for (std::size_t i = 0; i < f.coder.size() && i * kFeatures < f.features.size(); ++i)
        if (ClassIndex(f.coder[i]) >= 0 && std::isfinite(f.features[i * kFeatures])) rows.emplace_back(&f, i);
    }
    std::shuffle(rows.begin(), rows.end(), rng);
    rows.resize(std::min<std::size_t>(rows.size(), 40000));
    cv::Mat x(static_cast<int>(rows.size()), kFeatures, CV_32F), y(static_cast<int>(rows.size()), 1, CV_32S);
    for (std::size_t r = 0; r < rows.size(); ++r) {
      const float* f = rows[r].first->features.data() + rows[r].second * kFeatures;
      for (int j = 0; j < kFeatures; ++j) x.at<float>(static_cast<int>(r), j) = f[j];
      y.at<int>(static_cast<int>(r)) = ClassIndex(rows[r].first->coder[rows[r].second]);
    }
    auto forest = cv::ml::RTrees::create();
    forest->setMaxDepth(14);
    forest->setMinSampleCount(5);
    forest->setActiveVarCount(4);
    forest->setTermCriteria(cv::TermCriteria(cv::TermCriteria::MAX_ITER, 60, 0));
    forest->train(cv::ml::TrainData::create(x, cv::ml::ROW_SAMPLE, y));
    for (const File& f : files) {
      if (f.participant != out) continue;
      std::vector<fx::SampleClass> labels(f.coder.size(), fx::SampleClass::kUnclassified);
      const std::size_t n = std::min(f.coder.size(), f.features.size() / kFeatures);
      for (std::size_t i = 0; i < n; ++i) {
        const float* row = f.features.data() + i * kFeatures;
        if (!std::isfinite(row[0])) continue;
        cv::Mat sample(1, kFeatures, CV_32F, const_cast<float*>(row));
        labels[i] = ClassOf(static_cast<int>(forest->predict(sample)));
      }
      held[f.kind].push_back(ModeFiltered(labels, 5));
      held_files[f.kind].push_back(&f);
    }
  }
  std::printf(
      "| held out | dots: fixation κ | dots: pursuit κ | img: fixation κ | img: PSO κ "
      "|\n|---|---|---|---|---|\n");
  std::printf(
      "| random forest, %d features, labels mode-filtered over ±5 samples | %.2f | %.2f | %.2f | %.2f |\n",
      kFeatures, MeanKappa(held_files["dots"], held["dots"], fx::SampleClass::kFixation),
      MeanKappa(held_files["dots"], held["dots"], fx::SampleClass::kPursuit),
      MeanKappa(held_files["img"], held["img"], fx::SampleClass::kFixation),
      MeanKappa(held_files["img"], held["img"], fx::SampleClass::kPso));
  return 0;
}
