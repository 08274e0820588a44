#include "render/slurm.h"
#include "render/function_patterns.h"

#include "render/cli.h"
#include "render/image_io.h"
#include "render/merge.h"
#include "render/process.h"

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <sstream>
#include <thread>
#include <unistd.h>

namespace solidray {
namespace fs = std::filesystem;

namespace {

// Slurm's default MaxArraySize is 1001: array indices stay below 1000, and a render with more
// pieces is submitted as several arrays, each with its piece offset as the script's argument.
constexpr int kArrayChunk = 1000;

std::string stem_of(const SlurmRequest& r) { return fs::path(r.scene).stem().string(); }

// The frames the plan renders (frame 0 alone for a single picture).
std::vector<int> frames_of(const FramePlan& plan) {
  std::vector<int> frames;
  if (!plan.animated) return {0};
  for (int f = plan.first; f <= plan.last; f++) frames.push_back(f);
  return frames;
}

// The name of a frame's file inside a folder, as render names it.
std::string frame_name(const SlurmRequest& r, int frame) {
  const std::string base = stem_of(r) + ".png";
  return r.plan.animated ? frame_output_path(base, frame, r.plan.digits) : base;
}

std::string tile_dir(const SlurmRequest& r, int tile) {
  return r.out_dir + "/parts/tile-" + std::to_string(tile) + "-of-" + std::to_string(r.tiles);
}

// The fingerprint of a frame as its tasks compute it: the scene is parsed with the frame's values.
// Empty when the scene does not parse (its diagnostics are printed).
std::string frame_fingerprint(const SlurmRequest& r, int frame) {
  ParseOptions parse = r.parse;
  parse.image_width = r.render.width;
  parse.image_height = r.render.height;
  set_frame_values(r.plan, frame, parse);
  const ParseResult result = parse_scene_file(r.scene, with_pattern_functions(parse));
  if (!result.diagnostics.empty()) std::fputs(result.diagnostics.c_str(), stderr);
  if (result.error_count > 0 || !result.scene || !result.sources) return "";
  RenderOptions render = r.render;
  return render_fingerprint(*result.sources, parse, render);
}

// True when `path` is a finished piece: a part of this render, frame and tile.
bool piece_done(const SlurmRequest& r, const std::string& path, int frame, int tile, const std::string& fingerprint) {
  std::error_code ec;
  if (!fs::is_regular_file(path, ec)) return false;
  std::string error;
  const std::optional<StoredImage> image = read_stored_image(path, error);
  if (!image || !image->placement) return false;
  const std::optional<PartInfo> info = parse_part_text(image->placement->part);
  return info && info->full_width == r.render.width && info->full_height == r.render.height &&
         info->region == tile_rect(tile, r.tiles, r.render.width, r.render.height) && info->frame == frame &&
         info->fingerprint == fingerprint;
}

// True when the merged frame is there: a whole picture of the right size.
bool frame_done(const SlurmRequest& r, int frame) {
  std::error_code ec;
  const std::string path = frame_path(r, frame);
  if (!fs::is_regular_file(path, ec)) return false;
  std::string error;
  const std::optional<StoredImage> image = read_stored_image(path, error);
  return image && !image->placement && image->width == r.render.width && image->height == r.render.height;
}

// What is left to do: the pieces (by index: frame position × tiles + tile) and the frames to merge.
struct Work {
  std::vector<int> pieces;
  std::vector<int> frames;
};

// Everything, or with --resume what is not done; nullopt when the scene does not parse.
std::optional<Work> work_to_do(const SlurmRequest& r) {
  Work work;
  const std::vector<int> frames = frames_of(r.plan);
  for (size_t k = 0; k < frames.size(); k++) {
    const int frame = frames[k];
    // The first frame is always parsed: scene errors show here, not in a thousand task logs.
    const bool check = r.resume || k == 0;
    const std::string fingerprint = check ? frame_fingerprint(r, frame) : "";
    if (check && fingerprint.empty()) return std::nullopt;
    if (r.resume && frame_done(r, frame)) continue;
    work.frames.push_back(frame);
    for (int tile = 0; tile < r.tiles; tile++)
      if (!r.resume || !piece_done(r, piece_path(r, frame, tile), frame, tile, fingerprint))
        work.pieces.push_back(int(k) * r.tiles + tile);
  }
  return work;
}

std::string render_script(const SlurmRequest& r) {
  std::ostringstream s;
  s << "#!/bin/bash\n"
    << "# Written by `solidray slurm`: array task N renders piece OFFSET+N (OFFSET the first argument),\n"
    << "# tile (piece % tiles) of frame (first + piece / tiles). A piece is written under a temporary\n"
    << "# name and renamed when complete, so a failed, cancelled or timed-out task leaves none.\n"
    << "#SBATCH --job-name=solidray-" << stem_of(r) << "\n"
    << "#SBATCH --output=" << r.out_dir << "/slurm/logs/render-%A_%a.log\n"
    << "#SBATCH --cpus-per-task=" << r.cpus_per_task << "\n"
    << "#SBATCH --ntasks=1\n";
  if (!r.partition.empty()) s << "#SBATCH --partition=" << r.partition << "\n";
  if (!r.time_limit.empty()) s << "#SBATCH --time=" << r.time_limit << "\n";
  s << "set -euo pipefail\n"
    << "piece=$(( ${1:-0} + SLURM_ARRAY_TASK_ID ))\n"
    << "tiles=" << r.tiles << "\n"
    << "frame=$(( " << (r.plan.animated ? r.plan.first : 0) << " + piece / tiles ))\n"
    << "tile=$(( piece % tiles ))\n"
    << "dir=" << shell_quote(r.out_dir + "/parts") << "/tile-$tile-of-$tiles\n"
    << "mkdir -p \"$dir\"\n"
    << "exec " << shell_quote(r.self) << " render " << shell_quote(r.scene);
  for (const std::string& a : r.render_args) s << " " << shell_quote(a);
  if (r.plan.animated) s << " --subset \"$frame:$frame\"";
  s << " --tile \"$tile/$tiles\" --threads \"${SLURM_CPUS_PER_TASK:-1}\" --quiet -o \"$dir/\"" << shell_quote(stem_of(r) + ".png")
    << "\n";
  return s.str();
}

std::string merge_script(const SlurmRequest& r, const std::vector<int>& frames) {
  std::ostringstream s;
  s << "#!/bin/bash\n"
    << "# Written by `solidray slurm`: merges the pieces of each frame; runs once every piece is done.\n"
    << "#SBATCH --job-name=solidray-" << stem_of(r) << "-merge\n"
    << "#SBATCH --output=" << r.out_dir << "/slurm/logs/merge-%j.log\n"
    << "#SBATCH --cpus-per-task=1\n"
    << "#SBATCH --ntasks=1\n";
  if (!r.partition.empty()) s << "#SBATCH --partition=" << r.partition << "\n";
  if (!r.time_limit.empty()) s << "#SBATCH --time=" << r.time_limit << "\n";
  s << "set -euo pipefail\n";
  for (int frame : frames) {
    s << shell_quote(r.self) << " merge --quiet";
    for (int tile = 0; tile < r.tiles; tile++) s << " " << shell_quote(piece_path(r, frame, tile));
    s << " -o " << shell_quote(frame_path(r, frame)) << "\n";
  }
  return s.str();
}

// The pieces as sbatch --array lists, one per chunk of kArrayChunk: (offset, "3,7,10-12").
std::vector<std::pair<int, std::string>> array_lists(const std::vector<int>& pieces) {
  std::map<int, std::vector<int>> chunks;
  for (int p : pieces) chunks[p / kArrayChunk * kArrayChunk].push_back(p % kArrayChunk);
  std::vector<std::pair<int, std::string>> lists;
  for (const auto& [offset, ids] : chunks) {
    std::string list;
    for (size_t i = 0; i < ids.size();) {
      size_t j = i;
      while (j + 1 < ids.size() && ids[j + 1] == ids[j] + 1) j++;
      list += (list.empty() ? "" : ",") + std::to_string(ids[i]) + (j > i ? "-" + std::to_string(ids[j]) : "");
      i = j + 1;
    }
    lists.emplace_back(offset, list);
  }
  return lists;
}

bool write_text(const std::string& path, const std::string& text, bool executable) {
  std::ofstream out(path, std::ios::binary);
  out << text;
  out.close();
  if (!out) return false;
  if (executable) fs::permissions(path, fs::perms::owner_exec | fs::perms::group_exec | fs::perms::others_exec,
                                  fs::perm_options::add);
  return true;
}

// The shell commands that submit the arrays and then the merge (a script of its own, submit.sh).
std::string submit_commands(const SlurmRequest& r, const Work& work) {
  const std::string dir = r.out_dir + "/slurm";
  std::ostringstream s;
  s << "set -euo pipefail\ndeps=\n";
  for (const auto& [offset, list] : array_lists(work.pieces))
    s << "id=$(sbatch --parsable --array=" << list << " " << shell_quote(dir + "/render.sbatch") << " " << offset
      << ")\ndeps=\"$deps:${id%%;*}\"\necho \"render array ${id%%;*}\"\n";
  s << "if [ -n \"$deps\" ]; then dep=\"--dependency=afterok$deps --kill-on-invalid-dep=yes\"; else dep=; fi\n"
    << "id=$(sbatch --parsable $dep " << shell_quote(dir + "/merge.sbatch") << ")\necho \"merge ${id%%;*}\"\n";
  return s.str();
}

// Runs a program with the arguments and returns its stdout; `ok` false when it failed.
std::string capture(const std::vector<std::string>& argv, bool& ok, const std::string& log) {
  const std::string out = log + ".out";
  const ChildResult result = run_child(argv, {}, log, 1e9, out);
  ok = result.exit_code == 0;
  return read_file(out);
}

// Submits with sbatch; the job ids, render arrays first and the merge last; empty on failure.
std::vector<std::string> submit(const SlurmRequest& r, const Work& work) {
  const std::string sbatch = find_on_path("sbatch");
  if (sbatch.empty()) {
    std::fprintf(stderr, "solidray: error: 'sbatch' was not found on PATH (is this a Slurm login node?)\n");
    return {};
  }
  const std::string dir = r.out_dir + "/slurm";
  std::vector<std::string> ids;
  auto run_sbatch = [&](std::vector<std::string> argv) -> bool {
    argv.insert(argv.begin(), {sbatch, "--parsable"});
    bool ok = false;
    std::string out = capture(argv, ok, dir + "/sbatch.log");
    while (!out.empty() && (out.back() == '\n' || out.back() == '\r')) out.pop_back();
    const std::string id = out.substr(0, out.find(';'));
    if (!ok || id.empty()) {
      std::fprintf(stderr, "solidray: error: sbatch failed: %s\n", read_file(dir + "/sbatch.log").c_str());
      return false;
    }
    ids.push_back(id);
    return true;
  };
  for (const auto& [offset, list] : array_lists(work.pieces))
    if (!run_sbatch({"--array=" + list, dir + "/render.sbatch", std::to_string(offset)})) return {};
  std::vector<std::string> merge_args;
  if (!ids.empty()) {
    std::string dep = "--dependency=afterok";
    for (const std::string& id : ids) dep += ":" + id;
    merge_args = {dep, "--kill-on-invalid-dep=yes"};
  }
  merge_args.push_back(dir + "/merge.sbatch");
  if (!run_sbatch(merge_args)) return {};
  return ids;
}

// Slurm's states of jobs that have not ended.
bool is_active(const std::string& state) {
  static const std::set<std::string> kActive = {"PENDING", "RUNNING", "CONFIGURING", "COMPLETING", "SUSPENDED",
                                                "REQUEUED", "RESIZING", "SIGNALING", "STAGE_OUT", "REQUEUE_HOLD",
                                                "REQUEUE_FED", "RESV_DEL_HOLD", "STOPPED"};
  return kActive.count(state) > 0;
}

// Job (or array task) id -> state, from squeue (jobs it still knows, including finished ones for
// MinJobAge) and from sacct where accounting is on.
std::map<std::string, std::string> job_states(const std::vector<std::string>& ids, const std::string& log) {
  std::map<std::string, std::string> states;
  std::string list;
  for (const std::string& id : ids) list += (list.empty() ? "" : ",") + id;
  const std::string squeue = find_on_path("squeue");
  bool ok = false;
  if (!squeue.empty()) {
    std::istringstream lines(capture({squeue, "-h", "-r", "-t", "all", "-j", list, "-o", "%i %T"}, ok, log));
    for (std::string id, state; lines >> id >> state;) states[id] = state;
  }
  const std::string sacct = find_on_path("sacct");
  if (!sacct.empty()) {
    std::istringstream lines(capture({sacct, "-n", "-X", "-P", "-j", list, "-o", "JobID,State"}, ok, log));
    for (std::string line; std::getline(lines, line);) {
      const size_t bar = line.find('|');
      if (!ok || bar == std::string::npos) continue;
      std::string state = line.substr(bar + 1);
      state = state.substr(0, state.find(' '));  // "CANCELLED by 0"
      if (!states.count(line.substr(0, bar))) states[line.substr(0, bar)] = state;
    }
  }
  return states;
}

// Follows the jobs until none is active, printing a progress line; true when every frame merged.
bool wait_for(const SlurmRequest& r, const std::vector<std::string>& ids, const Work& work) {
  const std::string log = r.out_dir + "/slurm/squeue.log";
  const bool tty = isatty(2);
  std::string last;
  std::map<std::string, std::string> states;
  int unseen = 0;  // polls in a row in which Slurm knew none of the jobs
  for (;;) {
    states = job_states(ids, log);
    unseen = states.empty() ? unseen + 1 : 0;
    std::map<std::string, int> counts;
    bool active = false;
    for (const auto& [id, state] : states) {
      counts[state]++;
      active = active || is_active(state);
    }
    int pieces = 0, frames = 0;
    std::error_code ec;
    for (int frame : work.frames) {
      frames += fs::is_regular_file(frame_path(r, frame), ec);
      for (int tile = 0; tile < r.tiles; tile++) pieces += fs::is_regular_file(piece_path(r, frame, tile), ec);
    }
    std::string line = "slurm: " + std::to_string(pieces) + "/" + std::to_string(work.frames.size() * r.tiles) +
                       " pieces, " + std::to_string(frames) + "/" + std::to_string(work.frames.size()) + " frames;";
    for (const auto& [state, n] : counts) line += " " + std::to_string(n) + " " + state;
    if (line != last) {
      std::fprintf(stderr, tty ? "\r\033[K%s" : "%s\n", line.c_str());
      last = line;
    }
    // Jobs unknown to squeue right after submission would look finished: wait for them to show,
    // but not forever (a job Slurm has forgotten has ended; the files then tell the outcome).
    if ((!active && !states.empty()) || unseen > 60) break;
    std::this_thread::sleep_for(std::chrono::seconds(1));
  }
  if (tty) std::fputs("\n", stderr);
  int failed = 0;
  for (const auto& [id, state] : states)
    if (state != "COMPLETED") {
      std::fprintf(stderr, "solidray: job %s ended %s (log: %s/slurm/logs/)\n", id.c_str(), state.c_str(),
                   r.out_dir.c_str());
      failed++;
    }
  for (int frame : work.frames)
    if (!frame_done(r, frame)) {
      std::fprintf(stderr, "solidray: frame %s was not merged; `--resume` renders what is missing\n",
                   frame_path(r, frame).c_str());
      failed++;
    }
  return failed == 0;
}

}  // namespace

std::string piece_path(const SlurmRequest& r, int frame, int tile) { return tile_dir(r, tile) + "/" + frame_name(r, frame); }

std::string frame_path(const SlurmRequest& r, int frame) { return r.out_dir + "/" + frame_name(r, frame); }

int run_slurm(const SlurmRequest& r) {
  const std::string dir = r.out_dir + "/slurm";
  std::error_code ec;
  fs::create_directories(dir + "/logs", ec);
  if (ec) {
    std::fprintf(stderr, "solidray: error: cannot create '%s': %s\n", dir.c_str(), ec.message().c_str());
    return kExitIoError;
  }
  const std::optional<Work> work = work_to_do(r);
  if (!work) return kExitSceneError;
  if (!r.resume) {
    // A fresh run: pieces and frames of an earlier run must not pass for this one's.
    for (int frame : work->frames) {
      fs::remove(frame_path(r, frame), ec);
      for (int tile = 0; tile < r.tiles; tile++) fs::remove(piece_path(r, frame, tile), ec);
    }
  }
  const size_t total = frames_of(r.plan).size();
  if (work->frames.empty()) {
    std::fprintf(stderr, "solidray: all %zu frame%s of %s are done\n", total, total == 1 ? "" : "s", r.out_dir.c_str());
    return kExitOk;
  }
  const std::string submit_sh = "#!/bin/bash\n# Written by `solidray slurm`: submits the render arrays and the merge.\n" +
                                submit_commands(r, *work);
  if (!write_text(dir + "/render.sbatch", render_script(r), true) ||
      !write_text(dir + "/merge.sbatch", merge_script(r, work->frames), true) ||
      !write_text(dir + "/submit.sh", submit_sh, true)) {
    std::fprintf(stderr, "solidray: error: cannot write the scripts in '%s'\n", dir.c_str());
    return kExitIoError;
  }
  std::fprintf(stderr, "solidray: %zu piece%s to render (%d tile%s x %zu frame%s), %zu frame%s to merge; scripts in %s\n",
               work->pieces.size(), work->pieces.size() == 1 ? "" : "s", r.tiles, r.tiles == 1 ? "" : "s",
               work->frames.size(), work->frames.size() == 1 ? "" : "s", work->frames.size(),
               work->frames.size() == 1 ? "" : "s", dir.c_str());
  if (!r.submit) {
    std::printf("bash %s\n", shell_quote(dir + "/submit.sh").c_str());
    std::printf("# which runs:\n%s", submit_commands(r, *work).c_str());
    return kExitOk;
  }
  const std::vector<std::string> ids = submit(r, *work);
  if (ids.empty()) return kExitIoError;
  std::string list;
  for (const std::string& id : ids) list += (list.empty() ? "" : " ") + id;
  std::printf("submitted jobs %s (the last one merges)\n", list.c_str());
  std::fflush(stdout);
  write_text(dir + "/jobs", list + "\n", false);
  if (!r.wait) return kExitOk;
  return wait_for(r, ids, *work) ? kExitOk : kExitJobsFailed;
}

}  // namespace solidray
