// Decks as hostile input and outputs that never clobber: includes that climb out of the
// output folder, outputs over the files read, devices, FIFOs, symbolic links, file modes,
// all-or-none multi-file writes, temporaries on signals, input limits (files, bytes,
// repeats), non-regular inputs, lone-CR line ends, and files that are no deck at all.
#include <doctest/doctest.h>

#include <fcntl.h>
#include <signal.h>
#include <sys/resource.h>
#include <sys/stat.h>
#include <sys/sysmacros.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>
#include <string>
#include <thread>

#include "core/io/deck_io.h"
#include "core/io/file_io.h"
#include "core/io/input_files.h"
#include "core/io/output_files.h"
#include "core/model/labels.h"
#include "tests/cli/cli_runner.h"
#include "tests/support/test_paths.h"

using namespace mw;
namespace fs = std::filesystem;

namespace {

void put(const fs::path& p, const std::string& text) {
  fs::create_directories(p.parent_path());
  std::ofstream out(p, std::ios::binary);
  out << text;
  REQUIRE(out.good());
}

std::string get(const fs::path& p) { return test::read_text(p); }

// A quad in LS-DYNA fixed format: four nodes and one shell of part 1, in `nodes_file`
// (included) or in the main file.
std::string lsdyna_nodes(int first_label = 1) {
  std::ostringstream s;
  s << "*NODE\n";
  const double xy[4][2] = {{0, 0}, {10, 0}, {10, 10}, {0, 10}};
  for (int i = 0; i < 4; ++i) {
    char line[96];
    std::snprintf(line, sizeof line, "%8d%16.6f%16.6f%16.6f\n", first_label + i, xy[i][0], xy[i][1], 0.0);
    s << line;
  }
  return s.str();
}

std::string lsdyna_main(const std::string& include_name, bool nodes_here = false) {
  std::string s = "*KEYWORD\n";
  if (!include_name.empty()) s += "*INCLUDE\n" + include_name + "\n";
  if (nodes_here) s += lsdyna_nodes();
  s += "*PART\nquad\n         1         1         1\n*SECTION_SHELL\n         1\n       1.0\n";
  s += "*ELEMENT_SHELL\n       1       1       1       2       3       4\n*END\n";
  return s;
}

// Moves node `label` of the deck by 1 mm in z (an edit the writer must put in its card's file).
void move_node(io::Deck& d, Label label) {
  for (std::size_t i = 0; i < d.model.nodes.size(); ++i)
    if (d.model.nodes.label[i] == label) d.model.nodes.z[i] += 1.0;
  d.model.touch_positions();
}

std::size_t leftovers(const fs::path& dir) {
  std::size_t n = 0;
  std::error_code ec;
  for (const auto& e : fs::recursive_directory_iterator(dir, ec))
    if (e.path().filename().string().find(".mw-") != std::string::npos) ++n;
  return n;
}

test::CliRun cli(const std::string& name, const std::string& args) { return test::run_cli(name, args); }
std::string q(const fs::path& p) { return test::shell_quote(p.string()); }

}  // namespace

TEST_CASE("an include that climbs out of the main file's folder is never written above the output folder") {
  const fs::path root = test::output_dir("safe_escape");
  // The deck's include names lead out of its folder in every way the issue lists.
  for (const char* name : {"./../x.k", "sub/../../x.k"}) {
    CAPTURE(name);
    fs::remove_all(root);
    put(root / "in" / "main.k", lsdyna_main(name));
    put(root / "x.k", lsdyna_nodes());
    fs::create_directories(root / "in" / "sub");
    // Where the old writer put it: OUT's folder / include name.
    const fs::path out = root / "a" / "b" / "out" / "main.k";
    put(root / "a" / "b" / "x.k", "SENTINEL");
    Result<io::Deck> d = io::read_deck(root / "in" / "main.k");
    REQUIRE_MESSAGE(d.ok(), (d.ok() ? "" : d.error().to_string()));
    REQUIRE(d->source.files.size() == 2);
    // Unchanged: the include stays where it is, nothing is written outside OUT's tree.
    Result<io::WriteReport> w = io::write_deck(*d, out);
    REQUIRE_MESSAGE(w.ok(), (w.ok() ? "" : w.error().to_string()));
    CHECK(w->files_written.size() == 1);
    CHECK(get(root / "a" / "b" / "x.k") == "SENTINEL");
    CHECK(get(root / "x.k") == lsdyna_nodes());
    // With an edit in the include: refused, naming the include, and nothing written at all.
    fs::remove(out);
    move_node(*d, 2);
    w = io::write_deck(*d, out);
    REQUIRE_FALSE(w.ok());
    CHECK(w.error().message.find("outside the main file's folder tree") != std::string::npos);
    CHECK(w.error().message.find(std::string(name)) != std::string::npos);
    CHECK_FALSE(fs::exists(out));
    CHECK(get(root / "a" / "b" / "x.k") == "SENTINEL");
    CHECK(get(root / "x.k") == lsdyna_nodes());
  }
}

TEST_CASE("a nested include's ../../ and *INCLUDE_PATH ./../lib stay inside the output tree too") {
  const fs::path root = test::output_dir("safe_escape_nested");
  put(root / "in" / "main.k", lsdyna_main("sub/inner.k"));
  put(root / "in" / "sub" / "inner.k", "*KEYWORD\n*INCLUDE\n../../x.k\n*END\n");
  put(root / "x.k", lsdyna_nodes());
  put(root / "p" / "in2" / "main.k",
      std::string("*KEYWORD\n*INCLUDE_PATH\n./../lib\n") + lsdyna_main("nodes.k").substr(9));
  put(root / "p" / "lib" / "nodes.k", lsdyna_nodes());
  for (const fs::path& deck : {root / "in" / "main.k", root / "p" / "in2" / "main.k"}) {
    CAPTURE(deck);
    Result<io::Deck> d = io::read_deck(deck);
    REQUIRE_MESSAGE(d.ok(), (d.ok() ? "" : d.error().to_string()));
    move_node(*d, 3);
    const fs::path out = root / "o1" / "o2" / "main.k";
    put(root / "o1" / "x.k", "SENTINEL");
    put(root / "o1" / "lib" / "nodes.k", "SENTINEL");
    Result<io::WriteReport> w = io::write_deck(*d, out);
    REQUIRE_FALSE(w.ok());
    CHECK(get(root / "o1" / "x.k") == "SENTINEL");
    CHECK(get(root / "o1" / "lib" / "nodes.k") == "SENTINEL");
    CHECK(get(root / "x.k") == lsdyna_nodes());
    CHECK(get(root / "p" / "lib" / "nodes.k") == lsdyna_nodes());
    CHECK(leftovers(root) == 0);
  }
  // The command line: unchanged, the outside include is left where it is and named as it was.
  const test::CliRun r =
      cli("safe_escape_cli", "convert " + q(root / "in" / "main.k") + " " + q(root / "o1" / "o2" / "main.k") + " -p");
  CHECK(r.status == 0);
  CHECK(get(root / "o1" / "x.k") == "SENTINEL");
  CHECK(get(root / "x.k") == lsdyna_nodes());
}

TEST_CASE("an include named by an absolute path is never written beside OUT (the written deck would still read it)") {
  const fs::path root = test::output_dir("safe_absolute_include");
  put(root / "in" / "sub" / "nodes.k", lsdyna_nodes());
  put(root / "in" / "main.k", lsdyna_main(fs::absolute(root / "in" / "sub" / "nodes.k").string()));
  Result<io::Deck> d = io::read_deck(root / "in" / "main.k");
  REQUIRE_MESSAGE(d.ok(), (d.ok() ? "" : d.error().to_string()));
  move_node(*d, 2);
  Result<io::WriteReport> w = io::write_deck(*d, root / "out" / "main.k");
  REQUIRE_FALSE(w.ok());
  CHECK(w.error().message.find("absolute path") != std::string::npos);
  CHECK_FALSE(fs::exists(root / "out" / "sub" / "nodes.k"));
  CHECK(get(root / "in" / "sub" / "nodes.k") == lsdyna_nodes());
}

TEST_CASE("an output folder reached through a symbolic link out of the tree is not written through") {
  const fs::path root = test::output_dir("safe_symlinked_folder");
  put(root / "in" / "main.k", lsdyna_main("sub/nodes.k"));
  put(root / "in" / "sub" / "nodes.k", lsdyna_nodes());
  put(root / "victim" / "nodes.k", "SENTINEL");
  fs::create_directories(root / "out");
  fs::create_directory_symlink(root / "victim", root / "out" / "sub");  // planted in the output folder
  Result<io::Deck> d = io::read_deck(root / "in" / "main.k");
  REQUIRE(d.ok());
  move_node(*d, 1);
  Result<io::WriteReport> w = io::write_deck(*d, root / "out" / "main.k");
  CHECK_FALSE(w.ok());
  CHECK(get(root / "victim" / "nodes.k") == "SENTINEL");
}

TEST_CASE("no write replaces a file the command read unless asked (--in-place), compared by identity") {
  const fs::path root = test::output_dir("safe_inputs");
  const fs::path main = root / "deck.k", nodes = root / "nodes.k";
  put(main, lsdyna_main("nodes.k"));
  put(nodes, lsdyna_nodes());
  Result<io::Deck> d = io::read_deck(main);
  REQUIRE(d.ok());
  move_node(*d, 2);
  // relax deck.k -o deck_relaxed.k in the deck's own folder: the include would be rewritten.
  Result<io::WriteReport> w = io::write_deck(*d, root / "deck_relaxed.k");
  REQUIRE_FALSE(w.ok());
  CHECK(w.error().message.find("--in-place") != std::string::npos);
  CHECK(get(nodes) == lsdyna_nodes());
  CHECK_FALSE(fs::exists(root / "deck_relaxed.k"));
  // The same file under another name (a hard link) is still the input.
  fs::create_hard_link(main, root / "alias.k");
  fs::create_directories(root / "o");
  w = io::write_deck(*d, root / "alias.k");
  CHECK_FALSE(w.ok());
  // Asked for: the files read are replaced.
  w = io::write_deck(*d, main, io::WritePolicy{.in_place = true});
  REQUIRE_MESSAGE(w.ok(), (w.ok() ? "" : w.error().to_string()));
  CHECK(get(nodes) != lsdyna_nodes());

  // convert main.k nodes.k where nodes.k is main's own include: refused, data kept.
  put(nodes, lsdyna_nodes());
  const test::CliRun r = cli("safe_inputs_cli", "convert " + q(main) + " " + q(nodes));
  CHECK(r.status == 2);
  CHECK(r.err.find("--in-place") != std::string::npos);
  CHECK(get(nodes) == lsdyna_nodes());
  // relax over its own input, and reports over the deck: refused too.
  CHECK(cli("safe_inputs_cli2", "relax " + q(main) + " -o " + q(main)).status == 2);
  CHECK(cli("safe_inputs_cli3", "check " + q(main) + " --json " + q(nodes)).status == 2);
  CHECK(get(nodes) == lsdyna_nodes());
}

TEST_CASE("outputs are regular files only: devices, FIFOs, sockets and folders are refused; links written through") {
  const fs::path root = test::output_dir("safe_special");
  const fs::path fifo = root / "fifo";
  REQUIRE(::mkfifo(fifo.c_str(), 0644) == 0);
  Status s = io::write_output_file(fifo, "x");
  REQUIRE_FALSE(s.ok());
  CHECK(s.error().message.find("FIFO") != std::string::npos);
  CHECK(fs::is_fifo(fifo));
  CHECK_FALSE(io::write_output_file(root, "x").ok());  // a folder
  if (::geteuid() == 0) {
    // A stand-in for /dev/null: the same character device, made here.
    const fs::path dev = root / "null";
    REQUIRE(::mknod(dev.c_str(), S_IFCHR | 0666, makedev(1, 3)) == 0);
    s = io::write_output_file(dev, "x");
    REQUIRE_FALSE(s.ok());
    CHECK(s.error().message.find("character device") != std::string::npos);
    CHECK(fs::is_character_file(dev));
    put(root / "deck.k", lsdyna_main("", true));
    const test::CliRun r = cli("safe_special_cli", "convert " + q(root / "deck.k") + " " + q(dev) + " --to lsdyna");
    CHECK(r.status == 2);
    CHECK(fs::is_character_file(dev));
    CHECK(cli("safe_special_cli2", "generate --preset sample -o " + q(dev)).status != 0);
    CHECK(fs::is_character_file(dev));
  }
  // A symbolic link: its target gets the bytes, the link stays a link.
  put(root / "real.txt", "old");
  fs::create_symlink(root / "real.txt", root / "link.txt");
  REQUIRE(io::write_output_file(root / "link.txt", "new").ok());
  CHECK(fs::is_symlink(root / "link.txt"));
  CHECK(get(root / "real.txt") == "new");
  // A dangling link is not followed into a new file somewhere else.
  fs::create_symlink(root / "nowhere" / "x", root / "dangling");
  CHECK_FALSE(io::write_output_file(root / "dangling", "x").ok());
  CHECK_FALSE(fs::exists(root / "nowhere"));
}

TEST_CASE("an existing output keeps its mode; a read-only one is replaced only when forced") {
  const fs::path root = test::output_dir("safe_modes");
  const fs::path priv = root / "private.txt", ro = root / "readonly.txt";
  put(priv, "old");
  fs::permissions(priv, fs::perms::owner_read | fs::perms::owner_write);
  REQUIRE(io::write_output_file(priv, "new").ok());
  CHECK((fs::status(priv).permissions() & fs::perms::mask) == (fs::perms::owner_read | fs::perms::owner_write));
  put(ro, "old");
  fs::permissions(ro, fs::perms::owner_read | fs::perms::group_read | fs::perms::others_read);
  Status s = io::write_output_file(ro, "new");
  REQUIRE_FALSE(s.ok());
  CHECK(s.error().message.find("--force") != std::string::npos);
  CHECK(get(ro) == "old");
  REQUIRE(io::write_output_file(ro, "new", io::WritePolicy{.force = true}).ok());
  CHECK(get(ro) == "new");
  CHECK((fs::status(ro).permissions() & fs::perms::mask) ==
        (fs::perms::owner_read | fs::perms::group_read | fs::perms::others_read));
}

TEST_CASE("a multi-file write is all or none: a failure leaves every target as it was and no temporary") {
  const fs::path root = test::output_dir("safe_all_or_none");
  put(root / "a.txt", "A0");
  put(root / "b.txt", "B0");
  {
    // The second target cannot be written: nothing is replaced.
    io::OutputBatch batch;
    REQUIRE(batch.stage(root / "a.txt", "A1").ok());
    fs::create_directories(root / "dir");
    CHECK_FALSE(batch.stage(root / "dir", "B1").ok());
  }
  CHECK(get(root / "a.txt") == "A0");
  CHECK(leftovers(root) == 0);
  {
    // A check just before the renames fails: nothing is replaced.
    io::OutputBatch batch;
    REQUIRE(batch.stage(root / "a.txt", "A1").ok());
    REQUIRE(batch.stage(root / "b.txt", "B1").ok());
    CHECK_FALSE(batch.commit([] { return Status(make_error(ErrorCode::kChangedOnDisk, "changed")); }).ok());
  }
  CHECK(get(root / "a.txt") == "A0");
  CHECK(get(root / "b.txt") == "B0");
  CHECK(leftovers(root) == 0);
  {
    // The same file twice in one batch is refused.
    io::OutputBatch batch;
    REQUIRE(batch.stage(root / "a.txt", "A1").ok());
    CHECK_FALSE(batch.stage(root / "." / "a.txt", "A2").ok());
  }
  CHECK(get(root / "a.txt") == "A0");

  // A full disk while writing the include (RLIMIT_FSIZE stands in for it, in a child process):
  // main and include both stay at the old version.
  const fs::path main = root / "in" / "main.k";
  put(main, lsdyna_main("nodes.k"));
  put(root / "in" / "nodes.k", lsdyna_nodes() + "$" + std::string(20000, 'x') + "\n");
  Result<io::Deck> d = io::read_deck(main);
  REQUIRE(d.ok());
  move_node(*d, 1);
  const fs::path out = root / "out" / "main.k";
  put(out, "OLD MAIN");
  put(root / "out" / "nodes.k", "OLD NODES");
  const pid_t child = ::fork();
  REQUIRE(child >= 0);
  if (child == 0) {
    ::signal(SIGXFSZ, SIG_IGN);
    rlimit lim{8192, 8192};
    ::setrlimit(RLIMIT_FSIZE, &lim);
    Result<io::WriteReport> w = io::write_deck(*d, out);
    ::_exit(w.ok() ? 0 : 3);
  }
  int status = 0;
  REQUIRE(::waitpid(child, &status, 0) == child);
  CHECK(WIFEXITED(status));
  CHECK(WEXITSTATUS(status) == 3);
  CHECK(get(out) == "OLD MAIN");
  CHECK(get(root / "out" / "nodes.k") == "OLD NODES");
  CHECK(leftovers(root) == 0);
}

TEST_CASE("a long streamed stage, synced while it is written, holds its bytes; dropped or failed it leaves nothing") {
  // Past 16 MiB a streamed stage's data is synced on a thread of its own (output_files.cpp,
  // BackgroundDataSync); the file must still be exactly the bytes appended, and a stage that
  // is dropped or fails with that thread running must leave the target and no temporary.
  const fs::path root = test::output_dir("safe_long_stream");
  const fs::path target = root / "long.txt";
  const auto piece = [](int k) { return std::string(std::size_t{1} << 20, static_cast<char>('a' + k % 26)); };
  {
    io::OutputBatch batch;
    REQUIRE(batch.open_stage(target).ok());
    for (int k = 0; k < 48; ++k) REQUIRE(batch.append(piece(k)).ok());
    REQUIRE(batch.finish_stage().ok());
    REQUIRE(batch.commit().ok());
  }
  std::string want;
  for (int k = 0; k < 48; ++k) want += piece(k);
  CHECK(get(target) == want);
  put(target, "OLD");
  {
    io::OutputBatch batch;  // destroyed with the stage open: nothing replaced
    REQUIRE(batch.open_stage(target).ok());
    for (int k = 0; k < 40; ++k) REQUIRE(batch.append(piece(k)).ok());
  }
  CHECK(get(target) == "OLD");
  CHECK(leftovers(root) == 0);
  // A full disk at 24 MiB, after the first background sync (RLIMIT_FSIZE in a child).
  const pid_t child = ::fork();
  REQUIRE(child >= 0);
  if (child == 0) {
    ::signal(SIGXFSZ, SIG_IGN);
    rlimit lim{24u << 20, 24u << 20};
    ::setrlimit(RLIMIT_FSIZE, &lim);
    io::OutputBatch batch;
    if (!batch.open_stage(target).ok()) ::_exit(2);
    bool failed = false;
    for (int k = 0; k < 40 && !failed; ++k) failed = !batch.append(piece(k)).ok();
    ::_exit(failed && !batch.finish_stage().ok() ? 3 : 4);
  }
  int status = 0;
  REQUIRE(::waitpid(child, &status, 0) == child);
  CHECK(WIFEXITED(status));
  CHECK(WEXITSTATUS(status) == 3);
  CHECK(get(target) == "OLD");
  CHECK(leftovers(root) == 0);
}

TEST_CASE("temporaries are unpredictable and exclusive: a planted link cannot redirect an output") {
  const fs::path root = test::output_dir("safe_planted");
  put(root / "victim.txt", "SENTINEL");
  // The names older writers used.
  fs::create_symlink(root / "victim.txt", root / "out.png.tmp-meshwright");
  fs::create_symlink(root / "victim.txt", root / ".out.png.mw-tmp-0");
  REQUIRE(io::write_output_file(root / "out.png", "PNG").ok());
  CHECK(get(root / "victim.txt") == "SENTINEL");
  CHECK(get(root / "out.png") == "PNG");
}

TEST_CASE("killed while writing: targets stay whole; SIGINT and SIGTERM leave no temporary") {
  const fs::path root = test::output_dir("safe_signals");
  const std::string big_a(3 << 20, 'a'), big_b(3 << 20, 'b');
  put(root / "one.txt", big_a);
  put(root / "two.txt", big_a);
  std::mt19937 rng(12);
  const int signals[] = {SIGINT, SIGTERM, SIGKILL};
  int killed = 0;
  for (int round = 0; round < 36; ++round) {
    const int sig = signals[round % 3];
    const pid_t child = ::fork();
    REQUIRE(child >= 0);
    if (child == 0) {
      // The test framework's crash report in the child (its signal handler runs after ours) is noise.
      const int devnull = ::open("/dev/null", O_WRONLY);
      ::dup2(devnull, 1);
      ::dup2(devnull, 2);
      io::reinstall_temporary_cleanup_handlers();  // the test framework put its own in front
      for (int i = 0;; ++i) {
        io::OutputBatch batch;
        const std::string& t = i % 2 ? big_a : big_b;
        if (!batch.stage(root / "one.txt", t).ok() || !batch.stage(root / "two.txt", t).ok() || !batch.commit().ok())
          ::_exit(4);
      }
    }
    std::this_thread::sleep_for(std::chrono::microseconds(2000 + rng() % 60000));
    ::kill(child, sig);
    int status = 0;
    REQUIRE(::waitpid(child, &status, 0) == child);
    CHECK_FALSE((WIFEXITED(status) && WEXITSTATUS(status) == 4));
    killed += WIFSIGNALED(status) && WTERMSIG(status) == sig;
    for (const char* f : {"one.txt", "two.txt"}) {
      const std::string now = get(root / f);
      CHECK((now == big_a || now == big_b));  // whole, one version or the other
    }
    if (sig != SIGKILL) {
      CAPTURE(sig);
      for (const auto& e : fs::directory_iterator(root))
        if (e.path().filename().string().find(".mw-") != std::string::npos) MESSAGE("left behind: ", e.path().string());
      CHECK(leftovers(root) == 0);
    }
    // After SIGKILL only the instant of naming and renaming can leave a name behind.
    for (const auto& e : fs::directory_iterator(root))
      if (e.path().filename().string().find(".mw-") != std::string::npos) fs::remove(e.path());
  }
  CHECK(killed == 36);
}

TEST_CASE("input limits: files, bytes, repeats, and the 16-bit file index") {
  io::InputBudget clamp(io::InputLimits{.max_files = 100000});
  CHECK(clamp.limits().max_files == io::kMaxDeckFiles);

  const fs::path root = test::output_dir("safe_limits");
  // A diamond: each file includes the next twice; the last is large. Read naively it would be
  // read 2^20 times.
  const int levels = 20;
  for (int i = 0; i < levels; ++i) {
    const std::string next = "d" + std::to_string(i + 1) + ".k";
    put(root / ("d" + std::to_string(i) + ".k"), "*KEYWORD\n*INCLUDE\n" + next + "\n*INCLUDE\n" + next + "\n*END\n");
  }
  put(root / ("d" + std::to_string(levels) + ".k"), lsdyna_nodes() + "$" + std::string(1 << 20, 'x') + "\n");
  Result<io::Deck> d = io::read_deck(root / "d0.k");
  REQUIRE_FALSE(d.ok());
  CHECK(d.error().message.find("included more than") != std::string::npos);

  // Nastran, which had no include cap: 31 files of a few bytes, each including the next twice.
  for (int i = 0; i < 31; ++i) {
    const std::string next = "n" + std::to_string(i + 1) + ".bdf";
    put(root / ("n" + std::to_string(i) + ".bdf"), "INCLUDE '" + next + "'\nINCLUDE '" + next + "'\n");
  }
  put(root / "n31.bdf", "GRID,1,,0.,0.,0.\n");
  d = io::read_deck(root / "n0.bdf");
  REQUIRE_FALSE(d.ok());

  // Too many files, too many bytes.
  put(root / "m.k", lsdyna_main("nodes.k"));
  put(root / "nodes.k", lsdyna_nodes());
  io::ReadOptions few;
  few.limits.max_files = 1;
  d = io::read_deck(root / "m.k", std::nullopt, few);
  REQUIRE_FALSE(d.ok());
  CHECK(d.error().message.find("--max-files") != std::string::npos);
  io::ReadOptions small;
  small.limits.max_total_bytes = 200;
  d = io::read_deck(root / "m.k", std::nullopt, small);
  REQUIRE_FALSE(d.ok());
  CHECK(d.error().message.find("--max-input-gib") != std::string::npos);
  CHECK(io::read_deck(root / "m.k").ok());
  // A sparse file far beyond the limit is refused before a byte is read.
  {
    const int fd = ::open((root / "huge.k").c_str(), O_CREAT | O_WRONLY, 0644);
    REQUIRE(fd >= 0);
    REQUIRE(::ftruncate(fd, off_t{30} << 30) == 0);
    ::close(fd);
  }
  d = io::read_deck(root / "huge.k");
  REQUIRE_FALSE(d.ok());
  CHECK(d.error().message.find("GiB") != std::string::npos);
  const test::CliRun r = cli("safe_limits_cli", "info " + q(root / "huge.k"));
  CHECK(r.status == 2);
}

TEST_CASE("a FIFO, a folder or a device as deck, include or reference is refused at once, never waited on") {
  const fs::path root = test::output_dir("safe_fifo_input");
  const fs::path fifo = root / "nodes.k";
  REQUIRE(::mkfifo(fifo.c_str(), 0644) == 0);
  put(root / "main.k", lsdyna_main("nodes.k"));
  fs::create_directories(root / "dir.k");
  put(root / "main_dir.k", lsdyna_main("dir.k"));
  put(root / "main.bdf", "INCLUDE 'nodes.k'\n");
  put(root / "main.inp", "*INCLUDE, INPUT=nodes.k\n");
  put(root / "main_0000.rad", "#include nodes.k\n");
  // Each read runs in a child with an alarm: a hang fails the test instead of the suite.
  auto read_in_child = [](const fs::path& p) {
    const pid_t child = ::fork();
    REQUIRE(child >= 0);
    if (child == 0) {
      ::alarm(20);
      Result<io::Deck> d = io::read_deck(p);
      ::_exit(d.ok() ? 0 : 3);
    }
    int status = 0;
    ::waitpid(child, &status, 0);
    return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  };
  CHECK(read_in_child(fifo) == 3);
  CHECK(read_in_child(root / "main.k") == 3);
  CHECK(read_in_child(root / "main.bdf") == 3);
  CHECK(read_in_child(root / "main.inp") == 3);
  CHECK(read_in_child(root / "main_0000.rad") == 3);
  Result<io::Deck> d = io::read_deck(root / "main_dir.k");
  REQUIRE_FALSE(d.ok());
  CHECK(d.error().to_string().find("directory") != std::string::npos);
  d = io::read_deck(fifo);
  REQUIRE_FALSE(d.ok());
  CHECK(d.error().message.find("FIFO") != std::string::npos);
}

TEST_CASE("lone carriage-return line ends are refused with the line; CR LF is read") {
  const fs::path root = test::output_dir("safe_cr");
  std::string crlf, cr;
  for (char c : lsdyna_main("", true)) {
    crlf += c == '\n' ? std::string("\r\n") : std::string(1, c);
    cr += c == '\n' ? '\r' : c;
  }
  put(root / "crlf.k", crlf);
  put(root / "cr.k", cr);
  Result<io::Deck> d = io::read_deck(root / "crlf.k");
  REQUIRE_MESSAGE(d.ok(), (d.ok() ? "" : d.error().to_string()));
  CHECK(d->model.nodes.size() == 4);
  d = io::read_deck(root / "cr.k");
  REQUIRE_FALSE(d.ok());
  CHECK(d.error().message.find("carriage return") != std::string::npos);
  CHECK(d.error().line == 1);
}

// check_line_ends as it was before it ran in parallel pieces: the reference its result
// (line, column, message) must equal on any text.
static Status serial_line_ends(std::string_view text, const fs::path& path) {
  if (std::memchr(text.data(), '\0', std::min<std::size_t>(text.size(), 4096)) != nullptr) return ok_status();
  std::size_t pos = 0;
  while (pos < text.size()) {
    const void* hit = std::memchr(text.data() + pos, '\r', text.size() - pos);
    if (!hit) return ok_status();
    const std::size_t i = static_cast<std::size_t>(static_cast<const char*>(hit) - text.data());
    std::size_t j = i;
    while (j < text.size() && text[j] == '\r') ++j;
    if (j < text.size() && text[j] != '\n') {
      const std::size_t line_start = text.rfind('\n', i) == std::string_view::npos ? 0 : text.rfind('\n', i) + 1;
      const int line = 1 + static_cast<int>(std::count(text.data(), text.data() + i, '\n'));
      return make_error(ErrorCode::kParse,
                        "line ends with a lone carriage return (classic Mac OS line ends), which Meshwright does not "
                        "read; convert the file to LF or CR LF line ends (e.g. tr '\\r' '\\n')",
                        path.string(), line, static_cast<int>(i - line_start) + 1);
    }
    pos = j;
  }
  return ok_status();
}

TEST_CASE("check_line_ends: CR, CR LF, CR CR LF and mixed line ends, small and in parallel pieces") {
  const fs::path path = "deck.k";
  const auto same = [&](const std::string& text) {
    const Status got = io::check_line_ends(text, path);
    const Status want = serial_line_ends(text, path);
    REQUIRE(got.ok() == want.ok());
    if (!got.ok()) {
      CHECK(got.error().to_string() == want.error().to_string());
      CHECK(got.error().line == want.error().line);
      CHECK(got.error().column == want.error().column);
    }
    return got.ok();
  };
  CHECK(same("a\nb\n"));
  CHECK(same("a\r\nb\r\n"));
  CHECK(same("a\r\r\nb\r\n"));
  CHECK(same("a\r"));          // a CR at the very end: no line follows
  CHECK(same("a\r\r"));
  CHECK_FALSE(same("a\rb\n"));  // classic Mac OS
  CHECK_FALSE(same("a\nb\r\nc\rd\n"));  // mixed: LF, CR LF, then a lone CR on line 3
  CHECK_FALSE(same("\r\r\rx"));
  Status e = io::check_line_ends("x\r\ny\nzz\r\rw\n", path);
  REQUIRE_FALSE(e.ok());
  CHECK(e.error().line == 3);
  CHECK(e.error().column == 3);
  // Texts of several 1 MiB pieces: lone CRs and CR runs on and across piece edges, the first
  // of several in a later piece than others are checked in.
  const std::size_t piece = std::size_t{1} << 20;
  std::string big(5 * piece + 123, 'x');
  for (std::size_t i = 40; i < big.size(); i += 41) big[i] = '\n';
  for (std::size_t i = 80; i + 1 < big.size(); i += 4099) {
    big[i] = '\r';
    big[i + 1] = '\n';
  }
  CHECK(same(big));
  std::mt19937 rng(11);
  for (const std::size_t at : {piece - 1, piece, piece + 1, 3 * piece - 2, 4 * piece + 7, big.size() - 2}) {
    for (int run = 1; run <= 3 && at + run < big.size(); ++run) {
      std::string t = big;
      for (int r = 0; r < run; ++r) t[at + r] = '\r';
      t[at + run] = 'q';
      const std::size_t later = at + 2 * piece + rng() % 1000;  // a second lone CR after it
      if (later + 1 < t.size()) {
        t[later] = '\r';
        t[later + 1] = 'q';
      }
      CAPTURE(at);
      CAPTURE(run);
      CHECK_FALSE(same(t));
      // The same run followed by LF is a line end.
      t[at + run] = '\n';
      if (later + 1 < t.size()) t[later + 1] = '\n';
      CHECK(same(t));
    }
  }
}

TEST_CASE("a file that is no deck is bad input, not an empty model") {
  const fs::path root = test::output_dir("safe_not_a_deck");
  std::string binary;
  std::mt19937 rng(3);
  for (int i = 0; i < 4096; ++i) binary += static_cast<char>(rng() & 0xff);
  put(root / "random.k", binary);
  put(root / "empty.k", "");
  put(root / "readme.inp", "# Title\n\nSome *text* here.\n\n- a list\n");
  put(root / "deck.k", lsdyna_main("", true));
  put(root / "valid_empty.k", "*KEYWORD\n*END\n");
  for (const char* name : {"random.k", "empty.k", "readme.inp"}) {
    const std::string f = name;
    CAPTURE(f);
    Result<io::Deck> d = io::read_deck(root / f);
    REQUIRE_FALSE(d.ok());
    CHECK(d.error().message.find("this is not a") != std::string::npos);
  }
  CHECK_FALSE(io::read_deck(root / "deck.k", io::DeckFormat::kNastran).ok());
  CHECK(io::read_deck(root / "valid_empty.k").ok());
  for (const char* cmd_name : {"info", "check", "convert"}) {
    const std::string cmd = cmd_name;
    CAPTURE(cmd);
    const std::string extra = cmd == "convert" ? " " + q(root / "copy.k") : "";
    CHECK(cli("safe_not_a_deck_" + cmd, cmd + " " + q(root / "random.k") + extra).status == 2);
  }
  CHECK(cli("safe_not_a_deck_fmt", "info --format nastran " + q(root / "deck.k")).status == 2);
  CHECK_FALSE(fs::exists(root / "copy.k"));
}
