#include "server/export/zip_writer.hpp"

#include <gtest/gtest.h>
#include <zlib.h>

#include <filesystem>
#include <random>

#include "tests/support/zip_reader.hpp"

namespace leadtime::server::exports {
namespace {

namespace fs = std::filesystem;

fs::path temp_zip(const std::string& name) {
  return fs::temp_directory_path() / ("leadtime-zip-" + std::to_string(::getpid()) + "-" + name + ".zip");
}

// Text like a CSV of numbers, seeded: compressible but not trivially.
std::string sample_text(std::size_t bytes, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::string s;
  while (s.size() < bytes) {
    s += std::to_string(u(rng));
    s += (rng() % 8 == 0) ? '\n' : ',';
  }
  s.resize(bytes);
  return s;
}

TEST(ZipWriter, EntriesOfManyChunksReadBackByteForByteWithTheirCrc) {
  const fs::path path = temp_zip("chunks");
  // 3.5 chunks, written in uneven pieces; a second entry after it; an empty one.
  const std::string big = sample_text(ZipWriter::chunk_bytes * 7 / 2, 1);
  const std::string small = sample_text(1000, 2);
  {
    ZipWriter zip(path, ZipOptions{.level = 1, .strategy = Z_DEFAULT_STRATEGY, .compressors = 2});
    zip.begin_entry("big.csv");
    for (std::size_t at = 0; at < big.size(); at += 4093) zip.write(std::string_view(big).substr(at, 4093));
    zip.end_entry();
    zip.begin_entry("small.csv");
    zip.write(small);
    zip.end_entry();
    zip.begin_entry("empty.csv");
    zip.end_entry();
    zip.close();
    // Compressed: under 60 % of the text's size.
    EXPECT_LT(static_cast<double>(zip.bytes_written()), 0.6 * static_cast<double>(big.size() + small.size()));
  }
  test::ZipReader reader(path);
  EXPECT_EQ(reader.names(), (std::vector<std::string>{"big.csv", "small.csv", "empty.csv"}));
  EXPECT_EQ(reader.read("big.csv"), big);
  EXPECT_EQ(reader.read("small.csv"), small);
  EXPECT_EQ(reader.read("empty.csv"), "");
  fs::remove(path);
}

TEST(ZipWriter, OneCompressorAtLevelSixGivesTheSameBytesBack) {
  const fs::path path = temp_zip("one");
  const std::string text = sample_text(ZipWriter::chunk_bytes * 2 + 17, 3);
  {
    ZipWriter zip(path, ZipOptions{.level = 6, .strategy = Z_DEFAULT_STRATEGY, .compressors = 1});
    zip.begin_entry("a.txt");
    zip.write(text);
    zip.end_entry();
    zip.close();
  }
  test::ZipReader reader(path);
  EXPECT_EQ(reader.read("a.txt"), text);
  fs::remove(path);
}

TEST(ZipWriter, TheDefaultHuffmanCodingReadsBackAndStillCompresses) {
  const fs::path path = temp_zip("huffman");
  const std::string text = sample_text(ZipWriter::chunk_bytes + 5, 4);
  std::uint64_t bytes = 0;
  {
    ZipWriter zip(path);
    zip.begin_entry("h.csv");
    zip.write(text);
    zip.end_entry();
    zip.close();
    bytes = zip.bytes_written();
  }
  // Digits, commas and signs: about 3.7 bits a character instead of 8.
  EXPECT_LT(static_cast<double>(bytes), 0.55 * static_cast<double>(text.size()));
  test::ZipReader reader(path);
  EXPECT_EQ(reader.read("h.csv"), text);
  fs::remove(path);
}

TEST(ZipWriter, AFolderThatDoesNotExistIsAnErrorNamingThePath) {
  try {
    ZipWriter zip("/nonexistent-folder/x.zip");
    FAIL() << "no error";
  } catch (const std::exception& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent-folder/x.zip"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace leadtime::server::exports
