#pragma once

// Writes a zip archive of entries whose size is not known in advance, as they
// are produced, in bounded memory. minizip (Debian's libminizip) lays out the
// archive (headers, ZIP64, central directory); the deflate data is made here,
// one chunk at a time on compressor threads, so formatting rows and
// compressing them share the machine's cores. Each chunk is an independent
// raw deflate segment ended by a sync flush; their concatenation, closed by an
// empty final block, is one valid deflate stream (as pigz does it).

#include <condition_variable>
#include <cstdint>
#include <deque>
#include <filesystem>
#include <memory>
#include <mutex>
#include <string>
#include <string_view>
#include <thread>
#include <vector>

namespace leadtime::server::exports {

struct ZipOptions {
  int level = 1;  // zlib level: 1 is the fastest deflate
  // zlib strategy. Huffman codes alone (no LZ77 matches) are what a CSV of
  // numbers gains most from: 5 % larger than level 1's matching, 1.5 × faster.
  int strategy = 2;     // Z_HUFFMAN_ONLY
  int compressors = 2;  // threads compressing chunks
};

class ZipWriter {
 public:
  // Uncompressed bytes per chunk handed to a compressor.
  static constexpr std::size_t chunk_bytes = std::size_t{1} << 20;
  // Chunks filled, queued or being compressed at once: the bound on memory.
  static constexpr std::size_t chunks_in_flight = 6;

  // Creates (truncates) the archive; throws leadtime::Error naming the path.
  explicit ZipWriter(const std::filesystem::path& path, ZipOptions options = {});
  // Stops the compressors; an archive not closed is left incomplete (the
  // caller removes it).
  ~ZipWriter();
  ZipWriter(const ZipWriter&) = delete;
  ZipWriter& operator=(const ZipWriter&) = delete;

  void begin_entry(const std::string& name);
  // The current entry's bytes not yet handed on: append to it, then call
  // flush_if_full(). Never larger than chunk_bytes plus one append.
  [[nodiscard]] std::string& out() noexcept { return current_->in; }
  void flush_if_full() {
    if (current_->in.size() >= chunk_bytes) submit();
  }
  void write(std::string_view bytes) {
    current_->in.append(bytes);
    flush_if_full();
  }
  void end_entry();
  // Writes the central directory; throws if anything failed on the way.
  void close();

  // Compressed bytes in the file so far.
  [[nodiscard]] std::uint64_t bytes_written() const noexcept { return written_; }

 private:
  struct Chunk {
    std::string in;
    std::vector<unsigned char> out;
    std::size_t out_size = 0;
    std::uint32_t crc = 0;
    bool done = false;
    bool failed = false;
  };
  void submit();
  void compress_loop();
  // Writes every finished chunk at the front of the order; with `wait`, first
  // waits until the front one is finished.
  void write_finished(bool wait);
  void write_raw(const void* data, std::size_t size);

  std::filesystem::path path_;
  ZipOptions options_;
  void* zip_ = nullptr;  // minizip's zipFile
  bool in_entry_ = false;
  std::uint64_t entry_size_ = 0;
  std::uint32_t entry_crc_ = 0;
  std::uint64_t written_ = 0;

  std::vector<std::unique_ptr<Chunk>> pool_;
  Chunk* current_ = nullptr;
  mutable std::mutex mutex_;
  std::condition_variable work_ready_;
  std::condition_variable chunk_done_;
  std::deque<Chunk*> work_;   // waiting for a compressor
  std::deque<Chunk*> order_;  // submitted, in the order they are written
  std::vector<Chunk*> free_;
  bool stopping_ = false;
  std::vector<std::thread> threads_;
};

}  // namespace leadtime::server::exports
