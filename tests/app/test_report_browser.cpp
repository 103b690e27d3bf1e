// The report as a reader sees it: report.html of the committed smoke
// measurements, rendered by headless Chromium (Debian's `chromium`,
// installed by scripts/ensure-deps.sh). A probe appended to a copy of the
// page writes into the DOM what the browser laid out: how many images
// decoded, where the first figure starts, whether it comes before the
// collapsed details, and any Markdown left unrendered. Without Chromium the
// tests fail (they do not skip): the README's test command installs it.
//
// The last two tests break a page on purpose (a corrupt PNG, the figures
// moved below the details) and check that the probe sees it, so that a
// passing first test means something.

#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <sstream>
#include <string>

#include <gtest/gtest.h>

#include "tests/app/binary_fixture.hpp"

namespace fs = std::filesystem;

namespace {

constexpr int kWidth = 1280, kHeight = 800;  // one screen

// Runs when the page has loaded (every data: image decoded or failed) and
// writes one line into <pre id="probe">.
constexpr const char* kProbe = R"(<script>
window.addEventListener('load', function () {
  var imgs = Array.prototype.slice.call(document.images);
  var loaded = imgs.filter(function (i) { return i.complete && i.naturalWidth > 0; }).length;
  var fig = document.querySelector('figure img');
  var details = document.querySelector('details');
  var top = fig ? fig.getBoundingClientRect().top + window.scrollY : -1;
  var before = fig && details ? (fig.compareDocumentPosition(details) & Node.DOCUMENT_POSITION_FOLLOWING ? 1 : 0) : -1;
  var text = document.body.innerText;
  var markup = (text.indexOf('**') >= 0 || text.indexOf('`') >= 0 || text.indexOf('](') >= 0) ? 1 : 0;
  var p = document.createElement('pre');
  p.id = 'probe';
  p.textContent = 'images=' + imgs.length + ' loaded=' + loaded + ' first_top=' + Math.round(top) +
                  ' screen=' + window.innerHeight + ' before_details=' + before + ' markup=' + markup;
  document.body.appendChild(p);
});
</script>
)";

struct Probe {
  int images = -1, loaded = -1, first_top = -1, screen = -1, before_details = -1, markup = -1;
  std::string raw;  // the probe's line, or why there is none
};

// GRANRHEO_CHROMIUM, else chromium or chromium-browser in PATH; "" when none
// is executable.
std::string FindChromium() {
  if (const char* env = std::getenv("GRANRHEO_CHROMIUM"); env && *env) return ::access(env, X_OK) == 0 ? env : "";
  const char* path = std::getenv("PATH");
  std::stringstream dirs(path ? path : "/usr/bin:/bin");
  for (std::string d; std::getline(dirs, d, ':');)
    for (const char* name : {"chromium", "chromium-browser"})
      if (const fs::path p = fs::path(d) / name; ::access(p.c_str(), X_OK) == 0) return p.string();
  return "";
}

class ReportBrowser : public granrheo::testing::BinaryTest {
 protected:
  ReportBrowser() : BinaryTest("granrheo_browser") {}

  // `granrheo report` of the committed smoke measurements, with absolute
  // paths in, into dir_/rep; returns report.html's text.
  std::string MakeReport() {
    const std::string smoke = std::string(GRANRHEO_SOURCE_DIR) + "/data/reference/smoke";
    EXPECT_EQ(RunCommand("report '" + smoke + "' --out '" + (dir_ / "rep").string() + "'"), 0) << Err() << Out();
    return Slurp(dir_ / "rep" / "report.html");
  }

  // Renders `html` (a copy with the probe before </body>) at one screen's
  // size and reads the probe's line back from the dumped DOM.
  Probe Render(const std::string& html, const std::string& name) {
    Probe r;
    const std::string chromium = FindChromium();
    if (chromium.empty()) {
      r.raw = "no Chromium: install Debian's chromium (scripts/ensure-deps.sh does) or set GRANRHEO_CHROMIUM";
      return r;
    }
    std::string page = html;
    const auto body = page.rfind("</body>");
    page.insert(body == std::string::npos ? page.size() : body, kProbe);
    const fs::path file = dir_ / (name + ".html"), dom = dir_ / (name + ".dom");
    std::ofstream(file, std::ios::binary) << page;
    const std::string cmd = "timeout 120 '" + chromium + "' --headless --no-sandbox --disable-gpu --hide-scrollbars " +
                            "--user-data-dir='" + (dir_ / "profile").string() + "' --window-size=" +
                            std::to_string(kWidth) + "," + std::to_string(kHeight) +
                            " --virtual-time-budget=10000 --dump-dom 'file://" + file.string() + "' >'" +
                            dom.string() + "' 2>'" + (dir_ / (name + ".err")).string() + "'";
    const int status = std::system(cmd.c_str());
    const std::string out = Slurp(dom);
    const auto at = out.find("<pre id=\"probe\">");
    if (at == std::string::npos) {
      r.raw = "no probe in the DOM (exit status " + std::to_string(WEXITSTATUS(status)) + "): " +
              Slurp(dir_ / (name + ".err")).substr(0, 400);
      return r;
    }
    r.raw = out.substr(at + 16, out.find("</pre>", at) - at - 16);
    std::cout << name << ": " << r.raw << "\n";  // what the browser saw, in the test's log
    std::sscanf(r.raw.c_str(), "images=%d loaded=%d first_top=%d screen=%d before_details=%d markup=%d", &r.images,
                &r.loaded, &r.first_top, &r.screen, &r.before_details, &r.markup);
    return r;
  }
};

TEST_F(ReportBrowser, EveryFigureLoadsAndTheFirstIsOnTheFirstTwoScreens) {
  const std::string html = MakeReport();
  ASSERT_FALSE(html.empty());
  const Probe p = Render(html, "page");
  ASSERT_GT(p.images, 0) << p.raw;
  EXPECT_EQ(p.loaded, p.images) << "a figure did not decode: " << p.raw;
  EXPECT_GE(p.first_top, 0) << p.raw;
  EXPECT_LT(p.first_top, 2 * p.screen) << "the first figure starts below the second screen: " << p.raw;
  EXPECT_EQ(p.before_details, 1) << "the figures come after the collapsed details: " << p.raw;
  EXPECT_EQ(p.markup, 0) << "Markdown shown as text (**, `, ](): " << p.raw;
  // No path of this machine: the source tree's and the test's directories.
  for (const std::string f : {"report.md", "report.html"}) {
    const std::string text = Slurp(dir_ / "rep" / f);
    EXPECT_EQ(text.find(GRANRHEO_SOURCE_DIR), std::string::npos) << f;
    EXPECT_EQ(text.find(dir_.string()), std::string::npos) << f;
  }
}

TEST_F(ReportBrowser, AFigureThatDoesNotDecodeIsSeen) {
  std::string html = MakeReport();
  const auto at = html.find("base64,iVBORw0KGgo");
  ASSERT_NE(at, std::string::npos);
  html.replace(at + 40, 16, "!!!!not-a-png!!!");  // inside the first PNG's data
  const Probe p = Render(html, "corrupt");
  ASSERT_GT(p.images, 0) << p.raw;
  EXPECT_EQ(p.loaded, p.images - 1) << p.raw;
}

TEST_F(ReportBrowser, FiguresMovedBelowTheDetailsAreSeen) {
  std::string html = MakeReport();
  const auto from = html.find("<h2>Figures</h2>"), to = html.find("<h2>Details</h2>");
  ASSERT_NE(from, std::string::npos);
  ASSERT_NE(to, std::string::npos);
  ASSERT_LT(from, to);
  const std::string figures = html.substr(from, to - from);
  html.erase(from, to - from);
  html.insert(html.rfind("</body>"), figures);
  const Probe p = Render(html, "moved");
  ASSERT_GT(p.images, 0) << p.raw;
  EXPECT_EQ(p.before_details, 0) << p.raw;  // the first test's check fails on such a page
}

}  // namespace
