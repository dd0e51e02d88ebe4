// Run outputs: one OBJ per frame and stats.csv; PNG pictures for the lab.
#pragma once

#include <drape/frame_data.h>
#include <drape/model.h>
#include <drape/state.h>

#include <cstdint>
#include <cstdio>
#include <string>
#include <vector>

namespace drape {

// Writes positions, smooth normals, UVs and the faces not torn. Throws Error(kIo).
void write_obj(const std::string& path, const Model& model, const State& state);

// Faces whose edges all still hold a spring (the ones write_obj keeps).
std::size_t intact_triangle_count(const Model& model, const State& state);
// Whether triangle t's edges all still hold a spring.
bool triangle_intact(const Model& model, const State& state, std::size_t t);

// A CSV file written row by row and flushed after each write, so that a stopped run leaves a
// valid file. Throws Error(kIo) when it cannot be opened or written.
class CsvFile {
 public:
  CsvFile(const std::string& path, const char* header);
  // What a resumed run's file must hold: `rows` rows whose field `column` (a frame number) is at
  // most `last_frame`, the checkpoint's frame; with `one_per_frame`, frames 0, 1, ... in order.
  struct Resume {
    int column = 0;
    int last_frame = 0;
    std::size_t rows = 0;
    bool one_per_frame = true;
  };
  // Continues an existing file, as a resumed run does: the rows past the checkpoint's frame are
  // dropped (a killed run may have written past it), the rest kept, and new rows appended.
  // Throws Error(kInput), touching nothing, when the file is missing or its rows are not the
  // ones the checkpoint needs (check_resumable says so without writing).
  CsvFile(const std::string& path, const char* header, const Resume& resume);
  static void check_resumable(const std::string& path, const char* header, const Resume& resume);
  ~CsvFile();
  CsvFile(const CsvFile&) = delete;
  CsvFile& operator=(const CsvFile&) = delete;
  std::FILE* file() { return file_; }
  void flush();  // after the rows of one write

 private:
  std::FILE* file_ = nullptr;
  std::string path_;
};

// stats.csv, one row per frame.
class StatsWriter {
 public:
  explicit StatsWriter(const std::string& path) : csv_(path, header()) {}
  StatsWriter(const std::string& path, int last_frame)
      : csv_(path, header(), resume_rows(last_frame)) {}
  // Frames 0 .. last_frame, one row each.
  static CsvFile::Resume resume_rows(int last_frame) {
    return {0, last_frame, std::size_t(last_frame) + 1, true};
  }
  void write(const FrameStats& s);
  static const char* header();

 private:
  CsvFile csv_;
};

// reactions.csv, one row per frame: frame, time, then x, y, z (N) of each of
// Simulation::reactions()'s forces ("pin0_x, pin0_y, pin0_z, plane0_x, ...").
class ReactionsWriter {
 public:
  explicit ReactionsWriter(const std::string& path, const std::vector<std::string>& names)
      : csv_(path, header(names).c_str()) {}
  ReactionsWriter(const std::string& path, const std::vector<std::string>& names, int last_frame)
      : csv_(path, header(names).c_str(), StatsWriter::resume_rows(last_frame)) {}
  void write(int frame, double time, const Reactions& r);
  static std::string header(const std::vector<std::string>& names);

 private:
  CsvFile csv_;
};

// tears.csv: one row per edge torn or cut (Simulation::tears()).
class TearWriter {
 public:
  explicit TearWriter(const std::string& path) : csv_(path, header()) {}
  // Continues a resumed run's file: `tears` rows (those of frames up to `last_frame`) are in it.
  TearWriter(const std::string& path, int last_frame, std::size_t tears)
      : csv_(path, header(), resume_rows(last_frame, tears)), written_(tears) {}
  static CsvFile::Resume resume_rows(int last_frame, std::size_t tears) {
    return {1, last_frame, tears, false};
  }
  void write(const std::vector<TearEvent>& tears);  // the rows not written yet
  static const char* header();

 private:
  CsvFile csv_;
  std::size_t written_ = 0;
};

// Writes an 8-bit grey image (row 0 at the top) as PNG, atomically. Throws Error(kIo).
void write_png_gray(const std::string& path, int width, int height,
                    const std::vector<std::uint8_t>& pixels);

// 8-bit RGB pixels, row 0 at the top.
struct Image {
  int width = 0, height = 0;
  std::vector<std::uint8_t> rgb;
};

// Writes an RGB image as PNG, atomically. Throws Error(kIo).
void write_png_rgb(const std::string& path, const Image& image);

// run.toml: what made a run folder, so that `drape render` can rebuild its scene.
struct RunRecord {
  std::string scene;              // scene file (absolute path) or built-in name
  std::vector<std::string> sets;  // the run's --set overrides, in order
  int frames = 0;                 // frames 0 .. frames were computed
  int every = 1;                  // an OBJ every `every` frames
  int fps = 60;                   // frames per second of simulated time
  std::string fingerprint;        // Settings::fingerprint of the scene as run ("" = unknown)
  bool render = false;            // --render: a picture of every written frame, and a video
  int checkpoint_every = 30;      // --checkpoint-every (0 = none)
};
// Throws Error(kIo).
void write_run_record(const std::string& path, const RunRecord& record);
// Throws Error(kIo) for a missing file, Error(kInput) for a malformed one (naming file:line).
RunRecord read_run_record(const std::string& path);

// Reads an OBJ frame written by write_obj: positions and triangles. Throws Error(kIo) for a
// missing file, Error(kInput) for a malformed one.
void read_obj_frame(const std::string& path, std::vector<Vec3>& positions,
                    std::vector<std::int32_t>& triangles);
// The same, and `uv`: each vertex's texture coordinate (2 per vertex). A frame with one vt line
// per vertex (write_obj's layout) gives vertex i the i-th, so that a vertex no intact face uses
// keeps its own; another gives each vertex the first vt a face pairs it with, else (0, 0).
void read_obj_frame(const std::string& path, std::vector<Vec3>& positions,
                    std::vector<std::int32_t>& triangles, std::vector<float>& uv);

// The name of frame `frame`'s OBJ inside the output folder ("frame_0042.obj").
std::string frame_file_name(int frame);
// The name of frame `frame`'s picture inside the output folder's render/ ("frame_0042.png").
std::string picture_file_name(int frame);

}  // namespace drape
