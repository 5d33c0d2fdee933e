#include <unistd.h>

#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <sstream>

#include "commands.h"
#include "progress.h"
#include "reader_options.h"
#include "regard/core/sample_columns.h"
#include "regard/ingest/ingest.h"
#include "regard/ingest/quality.h"

namespace regard::app {
namespace {

std::string Fixed(double v, int digits) {
  if (!std::isfinite(v)) return "n/a";
  char b[64];
  std::snprintf(b, sizeof b, "%.*f", digits, v);
  return b;
}

void PrintText(const Recording& rec, const ingest::QualityReport& q, std::ostream& out) {
  const RecordingInfo& i = rec.info;
  const ingest::TimestampReport& t = q.timestamps;
  out << "file        " << i.source_file << "\n"
      << "format      " << i.format << "\n"
      << "device      " << i.device << "\n"
      << "clock       " << i.clock << "\n"
      << "samples     " << q.samples << " over " << Fixed(q.duration_s, 2) << " s\n"
      << "rate        measured " << Fixed(t.measured_rate_hz, 1) << " Hz (median step "
      << Fixed(ToMilliseconds(t.median_step), 3) << " ms, IQR " << Fixed(t.step_iqr_ms, 3) << " ms, 5-95% "
      << Fixed(t.step_p05_ms, 2) << "-" << Fixed(t.step_p95_ms, 2) << " ms)";
  if (std::isfinite(i.declared_rate_hz)) out << ", declared " << Fixed(i.declared_rate_hz, 1) << " Hz";
  out << "\ntimestamps  " << t.non_monotonic << " backwards, " << t.duplicates << " duplicates, "
      << t.clock_jumps << " clock jumps, " << t.gaps << " gaps (longest step "
      << Fixed(ToMilliseconds(t.longest_step), 1) << " ms)\n";
  for (int e = 0; e < kNumEyes; ++e) {
    const ingest::EyeQuality& eq = q.eyes[static_cast<std::size_t>(e)];
    if (!eq.present) continue;
    char head[32];
    std::snprintf(head, sizeof head, "%-12s", ToString(static_cast<Eye>(e)));
    out << head << "loss " << Fixed(100 * eq.loss_share, 1) << "%";
    std::string reasons;
    for (int s = 1; s < 9; ++s)
      if (eq.by_status[static_cast<std::size_t>(s)] > 0)
        reasons += (reasons.empty() ? "" : ", ") + std::to_string(eq.by_status[static_cast<std::size_t>(s)]) +
                   " " + ToString(static_cast<SampleStatus>(s));
    if (!reasons.empty()) out << " (" << reasons << ")";
    if (!rec.samples.eye(static_cast<Eye>(e)).has(field::kDirection))
      out << "; precision n/a (no directions"
          << (i.plane == PlaneKind::kScreenPixels ? ": give --screen for degrees)\n" : ")\n");
    else
      out << "; precision RMS-S2S " << Fixed(eq.precision_rms_s2s_deg, 3) << " deg, STD "
          << Fixed(eq.precision_std_deg, 3) << " deg (" << eq.precision_windows << " stable windows)\n";
  }
  if (std::isfinite(q.binocular_loss_share))
    out << "binocular   loss " << Fixed(100 * q.binocular_loss_share, 1) << "% (neither eye valid)\n";
  out << "also        " << q.head_poses << " head poses, " << q.imu_samples << " IMU samples, " << q.markers
      << " markers, " << q.vendor_events[0] << " vendor fixations, " << q.vendor_events[1] << " saccades, "
      << q.vendor_events[2] << " blinks\n";
  for (const SampleLabels& l : rec.labels)
    out << "labels      " << l.name << ": " << l.dictionary.size() - 1 << " distinct values\n";
  for (const std::string& c : i.conversions) out << "converted   " << c << "\n";
  for (const std::string& w : i.warnings) out << "warning     " << w << "\n";
}

}  // namespace

void AddInspect(CLI::App& app) {
  struct Args {
    ReaderArgs reader;
    bool json = false;
  };
  auto args = std::make_shared<Args>();
  CLI::App* cmd = app.add_subcommand("inspect", "Read a tracker log and print its data-quality summary");
  AddReaderOptions(cmd, &args->reader);
  cmd->add_flag("--json", args->json, "print the summary as JSON");
  cmd->callback([args] {
    ProgressLine progress;
    Result<Recording> rec = args->reader.Read(args->reader.file, &progress);
    if (!rec.ok()) {
      std::cerr << "regard inspect: " << rec.status().ToString() << "\n";
      g_exit_code = 1;
      return;
    }
    ingest::QualityOptions qo;
    qo.timestamps = args->reader.options.timestamps;
    progress.Step("measuring the quality of " + std::to_string(rec->samples.size()) + " samples");
    const ingest::QualityReport q = ingest::MeasureQuality(*rec, qo);
    progress.End();
    if (args->json)
      std::cout << ingest::QualityJson(*rec, q) << "\n";
    else
      PrintText(*rec, q, std::cout);
  });
}

namespace {

// One cell of `regard samples`' table: numbers in the shortest text that reads back to the same
// value (float32 as float32), statuses and labels by name, missing values as n/a.
void PutCell(const SampleColumn& c, std::size_t i, std::string* out) {
  char buf[32];
  switch (c.kind) {
    case SampleColumn::Kind::kTime:
      out->append(buf, std::to_chars(buf, buf + sizeof buf, c.at<Timestamp>(i)).ptr);
      return;
    case SampleColumn::Kind::kStatus:
      *out += ToString(c.at<SampleStatus>(i));
      return;
    case SampleColumn::Kind::kLabel: {
      const std::uint32_t code = c.at<std::uint32_t>(i);
      const std::string& v = code < c.dictionary->size() ? (*c.dictionary)[code] : std::string();
      *out += v.empty() ? "n/a" : v;
      return;
    }
    case SampleColumn::Kind::kFloat: {
      const float v = c.at<float>(i);
      if (!std::isfinite(v)) {
        *out += "n/a";
        return;
      }
      out->append(buf, std::to_chars(buf, buf + sizeof buf, v).ptr);
      return;
    }
  }
}

// The samples as a tab-separated table, streamed to a temporary file beside `path` and renamed, so
// that an interrupted run never leaves half a table.
Status WriteSamplesTsv(const Recording& rec, const std::string& path) {
  const std::vector<SampleColumn> cols = SampleColumns(rec);
  const std::string tmp = path + ".tmp-" + std::to_string(getpid());
  {
    std::ofstream f(tmp, std::ios::binary);
    if (!f) return IoError(path + ": cannot write (" + std::strerror(errno) + ")");
    std::string chunk;
    for (std::size_t c = 0; c < cols.size(); ++c) chunk += (c ? "\t" : "") + cols[c].name;
    chunk += '\n';
    for (std::size_t i = 0; i < rec.samples.size(); ++i) {
      for (std::size_t c = 0; c < cols.size(); ++c) {
        if (c) chunk += '\t';
        PutCell(cols[c], i, &chunk);
      }
      chunk += '\n';
      if (chunk.size() > (1u << 20)) {
        f.write(chunk.data(), static_cast<std::streamsize>(chunk.size()));
        chunk.clear();
      }
    }
    f.write(chunk.data(), static_cast<std::streamsize>(chunk.size()));
    if (!f.flush()) {
      std::filesystem::remove(tmp);
      return IoError(path + ": write failed (" + std::strerror(errno) + ")");
    }
  }
  std::error_code ec;
  std::filesystem::rename(tmp, path, ec);
  if (ec) {
    std::filesystem::remove(tmp);
    return IoError(path + ": cannot rename the written table into place (" + ec.message() + ")");
  }
  return OkStatus();
}

}  // namespace

void AddSamples(CLI::App& app) {
  struct Args {
    ReaderArgs reader;
    std::string out;
  };
  auto args = std::make_shared<Args>();
  CLI::App* cmd = app.add_subcommand("samples",
                                     "Write a recording's samples as a table (TSV: one column per field, as "
                                     "regard's Python module names them)");
  AddReaderOptions(cmd, &args->reader);
  cmd->add_option("--out", args->out, "the .tsv to write")->required();
  cmd->callback([args] {
    ProgressLine progress;
    Result<Recording> rec = args->reader.Read(args->reader.file, &progress);
    if (!rec.ok()) return void(g_exit_code = Fail("samples", rec.status()));
    progress.Step("writing " + std::to_string(rec->samples.size()) + " samples to " + args->out);
    if (Status s = WriteSamplesTsv(*rec, args->out); !s.ok()) return void(g_exit_code = Fail("samples", s));
    progress.End();
    std::cout << "wrote " << args->out << ": " << rec->samples.size() << " samples, "
              << SampleColumns(*rec).size() << " columns\n";
  });
}

void AddFormats(CLI::App& app) {
  CLI::App* cmd = app.add_subcommand("formats", "List the tracker formats regard reads");
  cmd->callback([] {
    for (const auto& f : ingest::ListFormats())
      std::printf("%-12s %s\n", f.name.c_str(), f.description.c_str());
  });
}

}  // namespace regard::app
