#include "anim/fit/tracks.h"

#include <charconv>
#include <cmath>
#include <fstream>
#include <map>
#include <optional>

#include <fmt/format.h>

#include "anim/core/input_error.h"
#include "anim/model/emotions.h"

namespace facefarm::fit {

namespace {

// One CSV field with the 1-based column where it starts (for messages).
struct Field {
  std::string text;
  int column = 1;
};

std::vector<Field> split_csv_line(const std::string& line) {
  std::vector<Field> out;
  std::size_t start = 0;
  for (;;) {
    const std::size_t comma = line.find(',', start);
    const std::size_t end = comma == std::string::npos ? line.size() : comma;
    Field f{line.substr(start, end - start), static_cast<int>(start) + 1};
    // Trim blanks (OpenFace writes ", X_0"); the column points at the first character.
    while (!f.text.empty() && (f.text.front() == ' ' || f.text.front() == '\t')) {
      f.text.erase(0, 1);
      ++f.column;
    }
    while (!f.text.empty() && (f.text.back() == ' ' || f.text.back() == '\t' || f.text.back() == '\r'))
      f.text.pop_back();
    out.push_back(std::move(f));
    if (comma == std::string::npos) break;
    start = comma + 1;
  }
  return out;
}

// A CSV file read line by line; errors name file:line:column.
class CsvFile {
 public:
  explicit CsvFile(const std::filesystem::path& file) : name_(file.string()), in_(file) {
    if (!in_) throw InputError({name_, 0, 0}, "", "cannot open the file");
  }
  // Next non-empty line; false at the end.
  bool next(std::vector<Field>& fields) {
    std::string line;
    while (std::getline(in_, line)) {
      ++line_;
      if (line.find_first_not_of(" \t\r") == std::string::npos) continue;
      fields = split_csv_line(line);
      return true;
    }
    return false;
  }
  [[noreturn]] void fail(int column, const std::string& field, const std::string& what) const {
    throw InputError({name_, line_, column}, field, what);
  }
  // A number; "nan"/"inf" parse (and are dropped by the callers), anything else fails.
  double number(const Field& f, const std::string& field) const {
    double v = 0;
    const char* b = f.text.data();
    const char* e = b + f.text.size();
    auto [p, ec] = std::from_chars(b, e, v);
    if (f.text.empty() || ec != std::errc() || p != e) {
      const std::string lower = [&] {
        std::string s = f.text;
        for (char& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
        return s;
      }();
      if (lower == "nan" || lower == "-nan") return std::nan("");
      if (lower == "inf" || lower == "+inf") return INFINITY;
      if (lower == "-inf") return -INFINITY;
      fail(f.column, field, fmt::format("expected a number, got \"{}\"", f.text));
    }
    return v;
  }
  int line() const { return line_; }
  const std::string& name() const { return name_; }

 private:
  std::string name_;
  std::ifstream in_;
  int line_ = 0;
};

// Header name -> column index; duplicate names are an error.
std::map<std::string, int> header_index(CsvFile& csv, const std::vector<Field>& header) {
  std::map<std::string, int> idx;
  for (int i = 0; i < static_cast<int>(header.size()); ++i)
    if (!idx.emplace(header[i].text, i).second)
      csv.fail(header[i].column, header[i].text, "this column name appears twice in the header");
  return idx;
}

int require_column(CsvFile& csv, const std::map<std::string, int>& idx, const std::string& name,
                   const std::string& expected) {
  auto it = idx.find(name);
  if (it == idx.end()) csv.fail(1, "header", fmt::format("missing column \"{}\"; expected {}", name, expected));
  return it->second;
}

// The row must have exactly as many fields as the header.
void check_width(CsvFile& csv, const std::vector<Field>& row, std::size_t width) {
  if (row.size() != width)
    csv.fail(row.size() > width ? row[width].column : row.back().column + static_cast<int>(row.back().text.size()),
             "row", fmt::format("expected {} comma-separated fields as in the header, got {}", width, row.size()));
}

}  // namespace

LandmarkTrack read_openface_csv(const std::filesystem::path& file, double min_confidence) {
  CsvFile csv(file);
  std::vector<Field> header;
  if (!csv.next(header)) csv.fail(0, "header", "empty file; expected an OpenFace 2.x CSV header");
  const auto idx = header_index(csv, header);
  const std::string expect = "an OpenFace 2.x CSV (timestamp, confidence, success, X_0..Z_67)";
  const int c_time = require_column(csv, idx, "timestamp", expect);
  const int c_conf = require_column(csv, idx, "confidence", expect);
  const int c_ok = require_column(csv, idx, "success", expect);
  std::array<std::array<int, 3>, kLandmarkCount> c_xyz{};
  for (int i = 0; i < kLandmarkCount; ++i)
    for (int k = 0; k < 3; ++k)
      c_xyz[i][k] = require_column(csv, idx, fmt::format("{}_{}", "XYZ"[k], i), expect);

  LandmarkTrack track;
  std::vector<Field> row;
  double last_time = -INFINITY;
  while (csv.next(row)) {
    check_width(csv, row, header.size());
    const double t = csv.number(row[c_time], "timestamp");
    const double conf = csv.number(row[c_conf], "confidence");
    const double ok = csv.number(row[c_ok], "success");
    if (!std::isfinite(t)) csv.fail(row[c_time].column, "timestamp", "expected a finite time in seconds");
    if (ok != 0 && ok != 1) csv.fail(row[c_ok].column, "success", "expected 0 or 1");
    std::array<Vec3, kLandmarkCount> p{};
    bool finite = true;
    for (int i = 0; i < kLandmarkCount; ++i)
      for (int k = 0; k < 3; ++k) {
        const int c = c_xyz[i][k];
        p[i][k] = csv.number(row[c], header[c].text);
        finite &= std::isfinite(p[i][k]);
      }
    if (ok == 0) {
      ++track.dropped.failed;
    } else if (!(conf >= min_confidence)) {
      ++track.dropped.low_confidence;
    } else if (!finite) {
      ++track.dropped.not_finite;
    } else {
      if (t <= last_time)
        csv.fail(row[c_time].column, "timestamp",
                 fmt::format("expected increasing times, got {} after {}", t, last_time));
      last_time = t;
      track.time_s.push_back(t);
      track.points.push_back(p);
    }
  }
  return track;
}

BoneTrack read_bones_csv(const std::filesystem::path& file) {
  CsvFile csv(file);
  std::vector<Field> header;
  if (!csv.next(header)) csv.fail(0, "header", "empty file; expected the header time,bone,x,y,z");
  const auto idx = header_index(csv, header);
  const std::string expect = "the columns time, bone, x, y, z";
  const int c_time = require_column(csv, idx, "time", expect);
  const int c_bone = require_column(csv, idx, "bone", expect);
  const int c_x = require_column(csv, idx, "x", expect);
  const int c_y = require_column(csv, idx, "y", expect);
  const int c_z = require_column(csv, idx, "z", expect);

  // Rows of one time are gathered; a time is complete with all 21 bones, each once.
  struct Frame {
    std::array<Vec3, anim::kBoneCount> bones{};
    std::array<bool, anim::kBoneCount> seen{};
    bool finite = true;
  };
  std::map<double, Frame> frames;
  std::vector<Field> row;
  while (csv.next(row)) {
    check_width(csv, row, header.size());
    const double t = csv.number(row[c_time], "time");
    if (!std::isfinite(t)) csv.fail(row[c_time].column, "time", "expected a finite time in seconds");
    const auto b = anim::bone_index(row[c_bone].text);
    if (!b)
      csv.fail(row[c_bone].column, "bone",
               fmt::format("expected one of the 21 bone names (e.g. lip.corner.l), got \"{}\"", row[c_bone].text));
    Frame& f = frames[t];
    if (f.seen[*b])
      csv.fail(row[c_bone].column, "bone", fmt::format("bone {} appears twice at time {}", row[c_bone].text, t));
    f.seen[*b] = true;
    const Vec3 p{csv.number(row[c_x], "x"), csv.number(row[c_y], "y"), csv.number(row[c_z], "z")};
    f.finite &= std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.z);
    f.bones[*b] = p;
  }
  BoneTrack track;
  for (const auto& [t, f] : frames) {
    bool complete = true;
    for (bool s : f.seen) complete &= s;
    if (!complete) {
      ++track.dropped.incomplete;
    } else if (!f.finite) {
      ++track.dropped.not_finite;
    } else {
      track.time_s.push_back(t);
      track.bones.push_back(f.bones);
    }
  }
  return track;
}

BoneTrack read_facefarm_csv(const std::filesystem::path& file) {
  CsvFile csv(file);
  std::vector<Field> header;
  if (!csv.next(header)) csv.fail(0, "header", "empty file; expected time_s,<bone>.x,<bone>.y,<bone>.z,...");
  if (header[0].text != "time_s")
    csv.fail(header[0].column, "header", fmt::format("expected the first column time_s, got \"{}\"", header[0].text));
  header_index(csv, header);
  // Column i -> (bone, coordinate).
  std::vector<std::pair<int, int>> target(header.size(), {-1, -1});
  for (std::size_t i = 1; i < header.size(); ++i) {
    const std::string& h = header[i].text;
    const auto dot = h.rfind('.');
    const auto b = dot == std::string::npos ? std::nullopt : anim::bone_index(h.substr(0, dot));
    const std::string c = dot == std::string::npos ? "" : h.substr(dot + 1);
    if (!b || (c != "x" && c != "y" && c != "z"))
      csv.fail(header[i].column, "header",
               fmt::format("expected a column <bone>.<x|y|z> (e.g. lip.corner.l.z), got \"{}\"", h));
    target[i] = {*b, c == "x" ? 0 : c == "y" ? 1 : 2};
  }
  BoneTrack track;
  track.offsets = true;
  std::vector<Field> row;
  double last_time = -INFINITY;
  while (csv.next(row)) {
    check_width(csv, row, header.size());
    const double t = csv.number(row[0], "time_s");
    if (!std::isfinite(t)) csv.fail(row[0].column, "time_s", "expected a finite time in seconds");
    std::array<Vec3, anim::kBoneCount> bones{};
    bool finite = true;
    for (std::size_t i = 1; i < row.size(); ++i) {
      const double v = csv.number(row[i], header[i].text);
      finite &= std::isfinite(v);
      bones[target[i].first][target[i].second] = v;
    }
    if (!finite) {
      ++track.dropped.not_finite;
      continue;
    }
    if (t <= last_time)
      csv.fail(row[0].column, "time_s", fmt::format("expected increasing times, got {} after {}", t, last_time));
    last_time = t;
    track.time_s.push_back(t);
    track.bones.push_back(bones);
  }
  return track;
}

}  // namespace facefarm::fit
