// The on-disk cache of built programs (backend/program_cache.hpp, Context::program): an entry
// loads only under its own key, a damaged one is never used, the environment picks the folder,
// and a context takes a program from an entry an earlier one left instead of building it.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "backend/buffer.hpp"
#include "backend/context.hpp"
#include "backend/kernel.hpp"
#include "backend/program_cache.hpp"
#include "tests/scoped_env.hpp"
#include "tests/test_context.hpp"
#include "tests/test_files.hpp"

namespace gesturecl {
namespace {

namespace fs = std::filesystem;
using testing::ScopedEnv;
using testing::ScratchDir;
using testing::test_context;

std::vector<unsigned char> bytes(const std::string& s) { return {s.begin(), s.end()}; }

std::string read_all(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

void write_all(const fs::path& p, const std::string& text) {
  std::ofstream out(p, std::ios::binary | std::ios::trunc);
  out << text;
}

TEST(ProgramCache, AnEntryLoadsUnderItsOwnKeyOnlyAndADamagedOneNever) {
  ScratchDir dir("gesturecl_program_cache");
  const ProgramCache cache(dir.path());
  const std::string key = ProgramCache::key("P", "1", "D", "2", "-O", "kernel source");
  const std::string other = ProgramCache::key("P", "1", "D", "2", "-O", "kernel source edited");
  EXPECT_NE(key, other);
  EXPECT_NE(cache.path_of(key), cache.path_of(other));
  EXPECT_FALSE(cache.load(key).has_value()) << "nothing stored yet";
  const std::string binary("binary\0bytes\n", 13);  // any bytes, a zero and a newline too
  ASSERT_TRUE(cache.store(key, bytes(binary)));
  ASSERT_TRUE(cache.load(key).has_value());
  EXPECT_EQ(*cache.load(key), bytes(binary));
  EXPECT_FALSE(cache.load(other).has_value());
  // No temporary file stays beside the entry.
  int files = 0;
  for (const auto& e : fs::directory_iterator(dir.path())) files += e.is_regular_file() ? 1 : 0;
  EXPECT_EQ(files, 1);

  const fs::path entry = cache.path_of(key);
  const std::string whole = read_all(entry);
  write_all(entry, whole.substr(0, whole.size() - 3));  // cut short
  EXPECT_FALSE(cache.load(key).has_value());
  write_all(entry, whole + "x");  // longer than it says
  EXPECT_FALSE(cache.load(key).has_value());
  write_all(entry, "not an entry" + whole);
  EXPECT_FALSE(cache.load(key).has_value());
  // Another key's entry written under this key's name (a hash collision) is not this key's.
  write_all(entry, whole);
  ASSERT_TRUE(cache.load(key).has_value()) << "whole again";
  ASSERT_TRUE(cache.store(other, bytes("theirs")));
  fs::copy_file(cache.path_of(other), entry, fs::copy_options::overwrite_existing);
  EXPECT_FALSE(cache.load(key).has_value());
  // A folder that cannot be made: no store, no error.
  write_all(dir.path() / "a_file", "x");
  EXPECT_FALSE(ProgramCache(dir.path() / "a_file" / "programs").store(key, bytes("b")));
}

TEST(ProgramCache, TheEnvironmentPicksTheFolder) {
  {
    ScopedEnv chosen("GESTURECL_PROGRAM_CACHE", "/some/folder");
    EXPECT_EQ(ProgramCache::from_env().folder(), fs::path("/some/folder"));
  }
  {
    ScopedEnv off("GESTURECL_PROGRAM_CACHE", "off");
    EXPECT_TRUE(ProgramCache::from_env().empty());
    EXPECT_NE(ProgramCache::from_env().describe().find("GESTURECL_PROGRAM_CACHE=off"), std::string::npos);
  }
  ScopedEnv unset("GESTURECL_PROGRAM_CACHE", nullptr);
  {
    ScopedEnv root("GESTURECL_CACHE_DIR", "/cache/root");
    EXPECT_EQ(ProgramCache::from_env().folder(), fs::path("/cache/root") / "programs");
  }
  ScopedEnv no_root("GESTURECL_CACHE_DIR", nullptr);
  {
    ScopedEnv xdg("XDG_CACHE_HOME", "/xdg");
    EXPECT_EQ(ProgramCache::from_env().folder(), fs::path("/xdg") / "gesturecl" / "programs");
  }
  ScopedEnv no_xdg("XDG_CACHE_HOME", nullptr);
  {
    ScopedEnv home("HOME", "/home/someone");
    EXPECT_EQ(ProgramCache::from_env().folder(), fs::path("/home/someone") / ".cache" / "gesturecl" / "programs");
  }
  ScopedEnv no_home("HOME", nullptr);
  EXPECT_TRUE(ProgramCache::from_env().empty());
  EXPECT_NE(ProgramCache::from_env().describe().find("none of"), std::string::npos);
}

// y = 3 x + y with smoke_axpy from ctx's program: the numbers, and the parameters' names where
// the driver reports them for a program built from source.
void expect_axpy_runs(Context& ctx, const std::vector<std::string>& names_from_source) {
  Kernel axpy(ctx, {"smoke.cl"}, "smoke_axpy");
  Buffer<float> x(ctx, std::vector<float>{1, 2, 3}), y(ctx, std::vector<float>{10, 20, 30});
  axpy.args(3, 3.0f, x, y).launch(3, 1);
  EXPECT_EQ(y.download(), (std::vector<float>{13, 26, 39}));
  if (!names_from_source.empty()) {
    EXPECT_EQ(axpy.arg_names(), names_from_source) << "names lost in the binary";
  }
}

TEST(ProgramCache, AContextTakesTheProgramAnEarlierOneStoredAndBuildsWhatIsDamaged) {
  ScratchDir dir("gesturecl_program_cache_ctx");
  const DeviceInfo device = test_context().device();
  std::vector<std::string> names;
  std::string key;
  {  // built from source, its binary stored by hand (a device's store policy aside)
    ScopedEnv off("GESTURECL_PROGRAM_CACHE", "off");
    Context plain(device);
    const cl::Program& p = plain.program({"smoke.cl"});
    EXPECT_EQ(plain.programs_built(), 1);
    names = Kernel(plain, {"smoke.cl"}, "smoke_axpy").arg_names();
    std::vector<std::vector<unsigned char>> binaries;
    ASSERT_EQ(p.getInfo(CL_PROGRAM_BINARIES, &binaries), CL_SUCCESS);
    ASSERT_EQ(binaries.size(), 1u);
    key = plain.program_key({"smoke.cl"});
    ASSERT_TRUE(ProgramCache(dir.path()).store(key, binaries[0]));
  }
  ScopedEnv chosen("GESTURECL_PROGRAM_CACHE", dir.path().string().c_str());
  {
    Context loaded(device);
    EXPECT_EQ(loaded.program_key({"smoke.cl"}), key) << "the same device, options and source: the same key";
    expect_axpy_runs(loaded, names);
    EXPECT_EQ(loaded.programs_loaded(), 1);
    EXPECT_EQ(loaded.programs_built(), 0);
    // Another program's key differs: built, not loaded.
    EXPECT_NE(loaded.program_key({"smoke.cl"}, "-DSOMETHING=1"), key);
  }
  {  // the entry cut short: built from source, and it still runs
    const fs::path entry = ProgramCache(dir.path()).path_of(key);
    const std::string whole = read_all(entry);
    write_all(entry, whole.substr(0, whole.size() / 2));
    Context rebuilt(device);
    expect_axpy_runs(rebuilt, names);
    EXPECT_EQ(rebuilt.programs_loaded(), 0);
    EXPECT_EQ(rebuilt.programs_built(), 1);
  }
}

// A context with a fresh folder leaves either the entry or the device's no-store note (where its
// binary cost more than its build); with the note there, no entry is written.
TEST(ProgramCache, ABuildLeavesAnEntryOrTheDevicesNoStoreNote) {
  ScratchDir dir("gesturecl_program_cache_note");
  ScopedEnv chosen("GESTURECL_PROGRAM_CACHE", dir.path().string().c_str());
  const DeviceInfo device = test_context().device();
  const ProgramCache cache(dir.path());
  const std::string device_key =
      ProgramCache::device_key(device.platform_name, device.platform_version, device.device_name, device.driver_version);
  std::string key;
  {
    Context first(device);
    expect_axpy_runs(first, {});
    key = first.program_key({"smoke.cl"});
  }
  const bool entry = fs::exists(cache.path_of(key)), note = fs::exists(cache.no_store_note(device_key));
  EXPECT_TRUE(entry != note) << "entry " << entry << ", note " << note;
  fs::remove(cache.path_of(key));
  cache.refuse_stores(device_key, "a test");
  ASSERT_TRUE(cache.stores_refused(device_key));
  EXPECT_NE(read_all(cache.no_store_note(device_key)).find("a test"), std::string::npos);
  {
    Context second(device);
    expect_axpy_runs(second, {});
    EXPECT_EQ(second.programs_built(), 1);
  }
  EXPECT_FALSE(fs::exists(cache.path_of(key))) << "stored despite the note";
}

}  // namespace
}  // namespace gesturecl
