// batch, sweep, encode and the report end to end on tiny settings (32x40, 2 spp, 5
// frames): the folders, frames and metadata each shot must have, the MP4s as ffprobe
// reads them back, the labelled sheets, the overlay plot, resume after kill -9, missing
// ffmpeg, bad input, and the report opened in headless Chromium.
#include <gtest/gtest.h>

#include <signal.h>
#include <unistd.h>

#include <OpenImageIO/imageio.h>
#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <regex>
#include <sstream>
#include <thread>

#include "renderer/farm/manifest.h"
#include "renderer/farm/subprocess.h"
#include "tests/support/facefarm_process.h"

namespace {

namespace fs = std::filesystem;

const std::vector<std::string> kSix = {"joy", "sadness", "surprise", "fear", "anger", "disgust"};

using facefarm::test::slurp;

fs::path scratch(const std::string& name) {
  return fs::temp_directory_path() / ("facefarm_jobs_" + name + "_" + std::to_string(::getpid()));
}

// The tiny scene: one joy segment of 1 s at 4 fps = frames 0..4, 32x40, 2 spp.
fs::path write_tiny_scene(const fs::path& dir, const std::string& extra = "") {
  fs::create_directories(dir);
  const fs::path scene = dir / "tiny_job.toml";
  std::ofstream(scene) << "[face]\nsubdivision_level = 1\n[animation]\nfps = 4\n"
                          "[[animation.timeline]]\nto = \"joy\"\nduration = 1.0\n"
                          "[render]\nresolution = [32, 40]\nspp = 2\n[output]\nshot = \"job\"\n"
                       << extra;
  return scene;
}

struct Result {
  int code = -1;
  std::string out, err;
};

pid_t spawn_facefarm(std::vector<std::string> args, const fs::path& dir) {
  return facefarm::test::spawn_facefarm(std::move(args), dir / "stdout", dir / "stderr");
}

Result wait_facefarm(pid_t pid, const fs::path& dir) {
  return {facefarm::test::wait_exit(pid), slurp(dir / "stdout"), slurp(dir / "stderr")};
}

Result facefarm(std::vector<std::string> args, const fs::path& dir) { return wait_facefarm(spawn_facefarm(args, dir), dir); }

// ffprobe's view of a video's first stream: codec, size, decoded frame count.
struct Probe {
  std::string codec;
  int width = 0, height = 0, frames = 0;
  std::string rate;
};
Probe probe(const fs::path& video) {
  const fs::path log = video.string() + ".probe";
  const auto ffprobe = facefarm::find_program("ffprobe");
  if (!ffprobe) return {};
  facefarm::run_process({ffprobe->string(), "-v", "error", "-count_frames", "-select_streams", "v:0", "-show_entries",
                         "stream=codec_name,width,height,nb_read_frames,r_frame_rate", "-of", "default=noprint_wrappers=1",
                         video.string()},
                        log);
  Probe p;
  std::stringstream s(slurp(log));
  for (std::string line; std::getline(s, line);) {
    const auto eq = line.find('=');
    if (eq == std::string::npos) continue;
    const std::string k = line.substr(0, eq), v = line.substr(eq + 1);
    if (k == "codec_name") p.codec = v;
    if (k == "width") p.width = std::atoi(v.c_str());
    if (k == "height") p.height = std::atoi(v.c_str());
    if (k == "nb_read_frames") p.frames = std::atoi(v.c_str());
    if (k == "r_frame_rate") p.rate = v;
  }
  fs::remove(log);
  return p;
}

std::pair<int, int> image_size(const fs::path& file) {
  auto in = OIIO::ImageInput::open(file.string());
  if (!in) return {0, 0};
  return {in->spec().width, in->spec().height};
}

// Rows and columns of image cells in a contact sheet: pixels other than the sheet's grey
// background (38) that lie in a vertical run of at least `min_run` of them (rendered
// cells; label text is far shorter), grouped into contiguous x and y bands.
std::pair<int, int> sheet_cell_grid(const fs::path& file, int min_run) {
  auto in = OIIO::ImageInput::open(file.string());
  if (!in) return {0, 0};
  const int w = in->spec().width, h = in->spec().height, nc = in->spec().nchannels;
  std::vector<std::uint8_t> px(static_cast<std::size_t>(w) * h * nc);
  in->read_image(0, 0, 0, nc, OIIO::TypeDesc::UINT8, px.data());
  auto ink = [&](int x, int y) {
    for (int c = 0; c < 3; ++c)
      if (px[(static_cast<std::size_t>(y) * w + x) * nc + c] != 38) return true;
    return false;
  };
  std::vector<char> col_used(w, 0), row_used(h, 0);
  for (int x = 0; x < w; ++x) {
    for (int y = 0; y < h;) {
      int end = y;
      while (end < h && ink(x, end)) ++end;
      if (end - y >= min_run) {
        col_used[x] = 1;
        for (int k = y; k < end; ++k) row_used[k] = 1;
      }
      y = end + 1;
    }
  }
  auto bands = [](const std::vector<char>& used) {
    int n = 0;
    for (std::size_t i = 0; i < used.size(); ++i) n += used[i] && (i == 0 || !used[i - 1]);
    return n;
  };
  return {bands(col_used), bands(row_used)};
}

std::string exr_attribute(const fs::path& exr, const std::string& key) {
  auto in = OIIO::ImageInput::open(exr.string());
  return in ? in->spec().get_string_attribute(key) : "";
}

int exr_count(const fs::path& dir) {
  int n = 0;
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(dir, ec))
    if (e.path().extension() == ".exr" && e.path().filename().string().front() != '.') ++n;
  return n;
}

// The six-emotion batch, run once (ctest runs every TEST in its own process, so the
// checks of its output are parts of one test below).
fs::path dir_;
Result result_;
fs::path job() { return dir_ / "out" / "job"; }

void check_SixShotFoldersWithFramesOfTheirEmotion() {
  ASSERT_EQ(result_.code, 0) << result_.err;
  for (const auto& e : kSix) {
    const fs::path shot = job() / e;
    EXPECT_EQ(exr_count(shot), 5) << shot;
    // The timeline's emotion segment now moves to this emotion: frame 4 is its apex.
    EXPECT_EQ(exr_attribute(shot / "frame.0004.exr", "facefarm:to_state"), e);
    EXPECT_TRUE(fs::exists(shot / "trajectory.png")) << shot;
    EXPECT_TRUE(fs::exists(shot / "trajectory.csv")) << shot;
    // Its manifest: every frame done, and the resolved scene is this emotion's.
    const facefarm::Manifest m = facefarm::read_manifest(facefarm::manifest_path(shot));
    EXPECT_EQ(m.frames.size(), 5u) << shot;
    for (const auto& [f, record] : m.frames) EXPECT_EQ(record.status, "done") << shot << " frame " << f;
    EXPECT_EQ(m.shot_frames, (std::vector<int>{0, 1, 2, 3, 4})) << shot;
    EXPECT_EQ(m.spp, 2);
    EXPECT_EQ(m.width, 32);
    EXPECT_EQ(m.height, 40);
    EXPECT_NE(m.resolved_scene.find("to = '" + e + "'"), std::string::npos) << m.resolved_scene;
  }
  EXPECT_EQ(exr_count(job()), 0) << "no frames outside the shot folders";
}

void check_EveryShotHasAnH264VideoOfItsFrames() {
  ASSERT_EQ(result_.code, 0) << result_.err;
  for (const auto& e : kSix) {
    const Probe p = probe(job() / e / (e + ".mp4"));
    EXPECT_EQ(p.codec, "h264") << e;
    EXPECT_EQ(p.frames, 5) << e;
    EXPECT_EQ(p.width, 32) << e;
    EXPECT_EQ(p.height, 40) << e;
    EXPECT_EQ(p.rate, "4/1") << e;
  }
}

void check_ContactSheetIsFourByTwoAndGridVideoThreeByTwo() {
  ASSERT_EQ(result_.code, 0) << result_.err;
  const auto [w, h] = image_size(job() / "contact_sheet.png");
  const Probe grid = probe(job() / "grid.mp4");
  EXPECT_EQ(grid.codec, "h264");
  EXPECT_EQ(grid.frames, 5);
  // Same cells in both: 4 vs 3 cells a row, 2 rows each, plus the same margins.
  ASSERT_GT(w, 0);
  const int cell = (w - grid.width) / (4 - 3);
  EXPECT_GE(cell, 32);
  EXPECT_EQ(w - 4 * cell, grid.width - 3 * cell);
  EXPECT_EQ(h, grid.height) << "two rows of the same cells";
  EXPECT_GT(h, 2 * 40);
}

void check_ReportListsEveryShotAndItsStatus() {
  ASSERT_EQ(result_.code, 0) << result_.err;
  const std::string html = slurp(job() / "index.html");
  EXPECT_NE(html.find("src=\"contact_sheet.png\""), std::string::npos);
  EXPECT_NE(html.find("src=\"grid.mp4\""), std::string::npos);
  for (const auto& e : kSix) {
    EXPECT_NE(html.find("src=\"" + e + "/" + e + ".mp4\""), std::string::npos) << e;
    EXPECT_NE(html.find("src=\"" + e + "/trajectory.png\""), std::string::npos) << e;
  }
  const std::regex done(R"(class="ok">5 / 5<)");
  EXPECT_EQ(std::distance(std::sregex_iterator(html.begin(), html.end(), done), std::sregex_iterator()), 6);
  EXPECT_EQ(html.find("http"), std::string::npos) << "no network links";
  EXPECT_EQ(html.find("<script"), std::string::npos) << "no script needed";
}

// The report opened from disk in headless Chromium: a copy of the page with a check
// script in front writes, for every <img> and <video>, whether it loaded
// (naturalWidth > 0; readyState >= HAVE_METADATA with a frame size), and every error
// event or console.error, into the DOM that --dump-dom prints.
void check_ReportLoadsInHeadlessChromiumWithoutErrors() {
  ASSERT_EQ(result_.code, 0) << result_.err;
  const auto chromium = facefarm::find_program("chromium");
  if (!chromium) {
    std::printf("[  SKIPPED ] chromium not installed (scripts/setup installs Debian's chromium)\n");
    return;
  }
  std::string page = slurp(job() / "index.html");
  const std::string check = R"(<script>
var errs=[];addEventListener('error',function(e){var t=e.target;errs.push(t&&t!==window?'load failed: '+(t.src||t.tagName):'error: '+e.message);},true);
var ce=console.error;console.error=function(){errs.push('console: '+Array.from(arguments).join(' '));ce.apply(console,arguments);};
var tries=0;function check(){var r=[],pending=0;
document.querySelectorAll('img').forEach(function(i){if(!i.complete)pending++;r.push('img '+i.getAttribute('src')+(i.complete&&i.naturalWidth>0?' ok':' FAIL'));});
document.querySelectorAll('video').forEach(function(v){var ok=v.readyState>=1&&v.videoWidth>0;if(!ok&&!v.error)pending++;r.push('video '+v.getAttribute('src')+(ok?' ok':' FAIL'));});
if(pending>0&&++tries<150){setTimeout(check,100);return;}
errs.forEach(function(e){r.push('ERROR '+e);});var p=document.createElement('pre');p.id='facefarm-check';p.textContent=r.join('\n');document.body.appendChild(p);}
document.addEventListener('DOMContentLoaded',function(){setTimeout(check,100);});
</script>)";
  page.replace(page.find("<head>"), 6, "<head>\n" + check);
  const fs::path check_page = job() / ".report_check.html";
  std::ofstream(check_page) << page;
  const fs::path profile = dir_ / "chromium_profile";
  std::vector<std::string> flags = {chromium->string(), "--headless", "--no-sandbox", "--disable-gpu", "--disable-quic",
                                    "--no-first-run", "--disable-background-networking", "--disable-component-update",
                                    "--disable-sync", "--user-data-dir=" + profile.string(),
                                    "--autoplay-policy=no-user-gesture-required"};
  auto with = [&](std::vector<std::string> extra) {
    std::vector<std::string> a = flags;
    a.insert(a.end(), extra.begin(), extra.end());
    return a;
  };
  const fs::path dom = dir_ / "dom.html";
  ASSERT_EQ(facefarm::run_process(with({"--virtual-time-budget=20000", "--dump-dom", "file://" + check_page.string()}), dom), 0);
  const std::string out = slurp(dom);
  const auto at = out.find("<pre id=\"facefarm-check\">");
  ASSERT_NE(at, std::string::npos) << "the check script did not finish:\n" << out.substr(0, 2000);
  const std::string report = out.substr(at, out.find("</pre>", at) - at);
  EXPECT_EQ(report.find("FAIL"), std::string::npos) << report;
  EXPECT_EQ(report.find("ERROR"), std::string::npos) << report;
  const std::regex ok(R"((img|video) \S+ ok)");
  EXPECT_EQ(std::distance(std::sregex_iterator(report.begin(), report.end(), ok), std::sregex_iterator()), 1 + 6 + 1 + 6)
      << report;
  // The page itself (no check script) as a picture, kept next to the test binary to look at.
  const fs::path shot = fs::current_path() / "report_screenshot.png";
  fs::remove(shot);
  facefarm::run_process(with({"--window-size=1200,1400", "--virtual-time-budget=5000",
                              "--screenshot=" + shot.string(), "file://" + (job() / "index.html").string()}),
                        dir_ / "screenshot.log");
  EXPECT_GT(image_size(shot).first, 0) << slurp(dir_ / "screenshot.log");
}

// Only the finishing, from the frames on disk: what the dependent farm job runs.
void check_FinishOnlyRewritesVideosWithoutRendering() {
  ASSERT_EQ(result_.code, 0) << result_.err;
  fs::remove(job() / "grid.mp4");
  fs::remove(job() / "joy" / "joy.mp4");
  const auto before = fs::last_write_time(job() / "joy" / "frame.0002.exr");
  const Result r = facefarm({"batch", (dir_ / "tiny_job.toml").string(), "--out", (dir_ / "out").string(),
                             "--finish-only"}, dir_);
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(r.out.find("rendered"), std::string::npos) << r.out;
  EXPECT_EQ(probe(job() / "grid.mp4").frames, 5);
  EXPECT_EQ(probe(job() / "joy" / "joy.mp4").frames, 5);
  EXPECT_EQ(fs::last_write_time(job() / "joy" / "frame.0002.exr"), before);
}

// encode on its own: frame rate, the lossless FFV1 copy and the GIF preview.
void check_EncodeWritesMp4FfV1AndGif() {
  ASSERT_EQ(result_.code, 0) << result_.err;
  const fs::path out = dir_ / "encoded" / "fear clip.mp4";  // a space: no shell anywhere
  fs::create_directories(out.parent_path());
  const Result r = facefarm({"encode", (job() / "fear").string(), "--fps", "8", "--out", out.string(),
                             "--lossless", "ffv1", "--preview", "gif"}, dir_);
  ASSERT_EQ(r.code, 0) << r.err;
  const Probe mp4 = probe(out);
  EXPECT_EQ(mp4.codec, "h264");
  EXPECT_EQ(mp4.frames, 5);
  EXPECT_EQ(mp4.rate, "8/1");
  const Probe mkv = probe(dir_ / "encoded" / "fear clip.mkv");
  EXPECT_EQ(mkv.codec, "ffv1");
  EXPECT_EQ(mkv.frames, 5);
  EXPECT_EQ(probe(dir_ / "encoded" / "fear clip.gif").codec, "gif");
  for (const auto& e : fs::directory_iterator(out.parent_path()))
    EXPECT_NE(e.path().filename().string().front(), '.') << "temporary left: " << e.path();
}

void check_EncodeWithoutFfmpegNamesThePackage() {
  ASSERT_EQ(result_.code, 0) << result_.err;
  ::setenv("FACEFARM_FFMPEG", "/nonexistent/ffmpeg", 1);
  const fs::path out = dir_ / "none.mp4";
  const Result r = facefarm({"encode", (job() / "joy").string(), "--out", out.string()}, dir_);
  ::unsetenv("FACEFARM_FFMPEG");
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.err.find("package `ffmpeg`"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(out));
}

// A batch of all six emotions on tiny settings, and everything made from it.
TEST(Jobs, SixEmotionBatch) {
  dir_ = scratch("batch");
  fs::remove_all(dir_);
  const fs::path scene = write_tiny_scene(dir_);
  result_ = facefarm({"batch", scene.string(), "--out", (dir_ / "out").string(), "--threads", "2"}, dir_);
  ASSERT_EQ(result_.code, 0) << result_.err;
  {
    SCOPED_TRACE("SixShotFoldersWithFramesOfTheirEmotion");
    check_SixShotFoldersWithFramesOfTheirEmotion();
  }
  {
    SCOPED_TRACE("EveryShotHasAnH264VideoOfItsFrames");
    check_EveryShotHasAnH264VideoOfItsFrames();
  }
  {
    SCOPED_TRACE("ContactSheetIsFourByTwoAndGridVideoThreeByTwo");
    check_ContactSheetIsFourByTwoAndGridVideoThreeByTwo();
  }
  {
    SCOPED_TRACE("ReportListsEveryShotAndItsStatus");
    check_ReportListsEveryShotAndItsStatus();
  }
  {
    SCOPED_TRACE("ReportLoadsInHeadlessChromiumWithoutErrors");
    check_ReportLoadsInHeadlessChromiumWithoutErrors();
  }
  {
    SCOPED_TRACE("FinishOnlyRewritesVideosWithoutRendering");
    check_FinishOnlyRewritesVideosWithoutRendering();
  }
  {
    SCOPED_TRACE("EncodeWritesMp4FfV1AndGif");
    check_EncodeWritesMp4FfV1AndGif();
  }
  {
    SCOPED_TRACE("EncodeWithoutFfmpegNamesThePackage");
    check_EncodeWithoutFfmpegNamesThePackage();
  }
  fs::remove_all(dir_);
}

TEST(Jobs, BadInputIsOneLineExitTwoNothingWritten) {
  const fs::path dir = scratch("bad");
  fs::remove_all(dir);
  const fs::path scene = write_tiny_scene(dir);
  const fs::path out = dir / "out";
  for (const auto& args : std::vector<std::vector<std::string>>{
           {"batch", scene.string(), "--out", out.string(), "--emotions", "joy,glee"},
           {"sweep", scene.string(), "--out", out.string(), "--vary", "animation.timeline[0].alpha"},
           {"sweep", scene.string(), "--out", out.string(), "--vary", "render.spp=2,abc"},
           {"sweep", scene.string(), "--out", out.string(), "--vary", "render.spp=2", "--bones", "nose"},
           {"encode", (dir / "nothing").string()}}) {
    const Result r = facefarm(args, dir);
    EXPECT_EQ(r.code, 2) << args[0] << " " << args.back() << ": " << r.err;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
    EXPECT_FALSE(fs::exists(out)) << args.back();
  }
  fs::remove_all(dir);
}

// A 2x2 sweep: alpha x target emotion; one folder per point, named by its values, whose
// frames carry those values; a 2x2 sheet with headers; one overlay plot.
TEST(Jobs, TwoByTwoSweep) {
  const fs::path dir = scratch("sweep");
  fs::remove_all(dir);
  const fs::path scene = write_tiny_scene(dir);
  const Result r = facefarm({"sweep", scene.string(), "--out", (dir / "out").string(), "--vary",
                             "animation.timeline[0].alpha=0.5,1", "--vary", "animation.timeline[0].to=joy,fear",
                             "--frames", "0,4", "--threads", "2"}, dir);
  ASSERT_EQ(r.code, 0) << r.err;
  const fs::path job = dir / "out" / "job";
  for (const auto& [name, alpha, emotion] : std::vector<std::tuple<std::string, std::string, std::string>>{
           {"alpha-0.5_to-joy", "0.5", "joy"}, {"alpha-0.5_to-fear", "0.5", "fear"},
           {"alpha-1_to-joy", "1", "joy"}, {"alpha-1_to-fear", "1", "fear"}}) {
    EXPECT_EQ(exr_count(job / name), 2) << name;
    EXPECT_EQ(exr_attribute(job / name / "frame.0004.exr", "facefarm:alpha"), alpha) << name;
    EXPECT_EQ(exr_attribute(job / name / "frame.0004.exr", "facefarm:to_state"), emotion) << name;
    EXPECT_EQ(probe(job / name / (name + ".mp4")).frames, 2) << name;
  }
  int folders = 0;
  for (const auto& e : fs::directory_iterator(job)) folders += e.is_directory();
  EXPECT_EQ(folders, 4);
  const auto [w, h] = image_size(job / "contact_sheet.png");
  EXPECT_GT(w, 2 * 32);
  EXPECT_GT(h, 2 * 40);
  // Exactly two columns and two rows of 32x40 cells (alpha by emotion).
  EXPECT_EQ(sheet_cell_grid(job / "contact_sheet.png", 30), std::make_pair(2, 2));
  EXPECT_EQ(probe(job / "grid.mp4").frames, 2);
  EXPECT_GT(image_size(job / "trajectories_overlay.png").first, 0);
  const std::string html = slurp(job / "index.html");
  EXPECT_NE(html.find("trajectories_overlay.png"), std::string::npos);
  EXPECT_NE(html.find("<th>animation.timeline[0].alpha</th>"), std::string::npos);
  fs::remove_all(dir);
}

// kill -9 in the middle of a batch, then the same batch again: only the frames that
// were missing are rendered, finished frames are not touched.
TEST(Jobs, KilledBatchResumesWithTheMissingFramesOnly) {
  const fs::path dir = scratch("kill");
  fs::remove_all(dir);
  const fs::path scene = write_tiny_scene(dir);
  const fs::path job = dir / "out" / "job";
  // 128 spp: frames long enough that the kill lands inside the job on a fast machine.
  const std::vector<std::string> args = {"batch", scene.string(), "--out", (dir / "out").string(), "--emotions",
                                         "joy,fear", "--spp", "128", "--no-finish", "--threads", "2"};
  const pid_t pid = spawn_facefarm(args, dir);
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(120);
  while (exr_count(job / "joy") < 2 && std::chrono::steady_clock::now() < deadline)
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  kill(pid, SIGKILL);
  wait_facefarm(pid, dir);
  std::map<fs::path, fs::file_time_type> before;
  for (const auto& shot : {"joy", "fear"})
    if (fs::exists(job / shot))
      for (const auto& e : fs::directory_iterator(job / shot))
      if (e.path().extension() == ".exr") before[e.path()] = fs::last_write_time(e.path());
  ASSERT_GE(before.size(), 2u);
  ASSERT_LT(before.size(), 10u) << "the kill came after the whole batch";

  const Result r = facefarm(args, dir);
  ASSERT_EQ(r.code, 0) << r.err;
  const std::regex rendered(R"(\) done in )");
  const std::string log = r.out + r.err;  // progress lines go to stderr
  EXPECT_EQ(std::distance(std::sregex_iterator(log.begin(), log.end(), rendered), std::sregex_iterator()),
            static_cast<long>(10 - before.size()))
      << log;
  EXPECT_EQ(exr_count(job / "joy"), 5);
  EXPECT_EQ(exr_count(job / "fear"), 5);
  for (const auto& [file, time] : before) EXPECT_EQ(fs::last_write_time(file), time) << file;
  fs::remove_all(dir);
}

// One rendered shot finished on its own (what the Slurm finishing job of `submit render`
// runs): its MP4 and its index.html beside the frames, the report linking the video and
// counting the frames; without frames it renders nothing (the report says 0 / 5).
TEST(Jobs, RenderFinishOnlyWritesTheShotsVideoAndReport) {
  const fs::path dir = scratch("render_finish");
  fs::remove_all(dir);
  const fs::path scene = write_tiny_scene(dir);
  const std::vector<std::string> render = {"render", scene.string(), "--out", (dir / "out").string(), "--threads", "2"};
  std::vector<std::string> finish = render;
  finish.push_back("--finish-only");
  const fs::path shot = dir / "out" / "job";

  Result r = facefarm(finish, dir);
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(exr_count(shot), 0) << "--finish-only renders nothing";
  EXPECT_NE(slurp(shot / "index.html").find(">0 / 5</td>"), std::string::npos);

  ASSERT_EQ(facefarm(render, dir).code, 0);
  r = facefarm(finish, dir);
  ASSERT_EQ(r.code, 0) << r.err;
  const Probe p = probe(shot / "job.mp4");
  EXPECT_EQ(p.codec, "h264");
  EXPECT_EQ(p.frames, 5);
  EXPECT_EQ(p.width, 32);
  EXPECT_EQ(p.height, 40);
  const std::string html = slurp(shot / "index.html");
  EXPECT_NE(html.find("<video class=\"\" src=\"job.mp4\""), std::string::npos) << html;
  EXPECT_NE(html.find("<img class=\"\" src=\"trajectory.png\""), std::string::npos) << html;
  EXPECT_NE(html.find("<td class=\"ok\">5 / 5</td>"), std::string::npos) << html;
  EXPECT_NE(html.find("<td>manifest.json</td>"), std::string::npos) << html;
  EXPECT_FALSE(fs::exists(shot / "contact_sheet.png")) << "one shot: no contact sheet";
  EXPECT_FALSE(fs::exists(shot / "grid.mp4")) << "one shot: no grid video";
  fs::remove_all(dir);
}

}  // namespace
