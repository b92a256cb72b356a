#include "server/export/zip_writer.hpp"

#include <minizip/zip.h>
#include <zlib.h>

#include <ctime>

#include "shared/core/error.hpp"

namespace leadtime::server::exports {
namespace {

static_assert(ZipOptions{}.strategy == Z_HUFFMAN_ONLY);

zipFile as_zip(void* z) noexcept {
  return static_cast<zipFile>(z);
}

zip_fileinfo file_info_now() noexcept {
  const std::time_t t = std::time(nullptr);
  std::tm local{};
  localtime_r(&t, &local);
  zip_fileinfo info{};
  info.tmz_date.tm_sec = static_cast<uInt>(local.tm_sec);
  info.tmz_date.tm_min = static_cast<uInt>(local.tm_min);
  info.tmz_date.tm_hour = static_cast<uInt>(local.tm_hour);
  info.tmz_date.tm_mday = static_cast<uInt>(local.tm_mday);
  info.tmz_date.tm_mon = static_cast<uInt>(local.tm_mon);
  info.tmz_date.tm_year = static_cast<uInt>(local.tm_year + 1900);
  return info;
}

// The end of every entry's deflate data: an empty block with BFINAL set
// (fixed Huffman codes, just the end-of-block code).
constexpr unsigned char final_empty_block[2] = {0x03, 0x00};

}  // namespace

ZipWriter::ZipWriter(const std::filesystem::path& path, ZipOptions options) : path_(path), options_(options) {
  zip_ = zipOpen64(path.c_str(), APPEND_STATUS_CREATE);
  if (zip_ == nullptr) throw Error("export file '" + path.string() + "': cannot create it");
  pool_.reserve(chunks_in_flight);
  for (std::size_t i = 0; i < chunks_in_flight; ++i) {
    pool_.push_back(std::make_unique<Chunk>());
    pool_.back()->in.reserve(chunk_bytes + chunk_bytes / 16);
    if (i > 0) free_.push_back(pool_.back().get());
  }
  current_ = pool_.front().get();
  const int n = options_.compressors < 1 ? 1 : options_.compressors;
  for (int i = 0; i < n; ++i) threads_.emplace_back([this] { compress_loop(); });
}

ZipWriter::~ZipWriter() {
  {
    const std::lock_guard lock(mutex_);
    stopping_ = true;
  }
  work_ready_.notify_all();
  for (auto& t : threads_) t.join();
  if (zip_ != nullptr) zipClose(as_zip(zip_), nullptr);
}

void ZipWriter::begin_entry(const std::string& name) {
  const zip_fileinfo info = file_info_now();
  // Raw: the deflate data comes from the compressors; ZIP64 since a stream
  // may pass 4 GiB.
  const int rc =
      zipOpenNewFileInZip4_64(as_zip(zip_), name.c_str(), &info, nullptr, 0, nullptr, 0, nullptr, Z_DEFLATED,
                              options_.level, 1, -MAX_WBITS, DEF_MEM_LEVEL, Z_DEFAULT_STRATEGY, nullptr, 0, 0, 0, 1);
  if (rc != ZIP_OK) throw Error("export file '" + path_.string() + "': cannot start entry " + name);
  in_entry_ = true;
  entry_size_ = 0;
  entry_crc_ = static_cast<std::uint32_t>(crc32(0L, Z_NULL, 0));
}

void ZipWriter::end_entry() {
  if (!current_->in.empty()) submit();
  for (;;) {
    {
      const std::lock_guard lock(mutex_);
      if (order_.empty()) break;
    }
    write_finished(true);
  }
  write_raw(final_empty_block, sizeof final_empty_block);
  if (zipCloseFileInZipRaw64(as_zip(zip_), entry_size_, entry_crc_) != ZIP_OK) {
    throw Error("export file '" + path_.string() + "': cannot finish an entry (disk full?)");
  }
  in_entry_ = false;
}

void ZipWriter::close() {
  if (in_entry_) end_entry();
  const int rc = zipClose(as_zip(zip_), nullptr);
  zip_ = nullptr;
  if (rc != ZIP_OK) throw Error("export file '" + path_.string() + "': cannot write its directory (disk full?)");
}

void ZipWriter::submit() {
  Chunk* const filled = current_;
  {
    const std::lock_guard lock(mutex_);
    filled->done = false;
    order_.push_back(filled);
    work_.push_back(filled);
  }
  work_ready_.notify_one();
  // The next chunk to fill: a free one, else the oldest once it is written.
  for (bool wait = false;; wait = true) {
    write_finished(wait);
    const std::lock_guard lock(mutex_);
    if (!free_.empty()) {
      current_ = free_.back();
      free_.pop_back();
      return;
    }
  }
}

void ZipWriter::write_finished(bool wait) {
  for (;;) {
    Chunk* c = nullptr;
    {
      std::unique_lock lock(mutex_);
      if (order_.empty()) return;
      if (wait) chunk_done_.wait(lock, [this] { return order_.front()->done; });
      if (!order_.front()->done) return;
      c = order_.front();
      order_.pop_front();
    }
    wait = false;
    if (c->failed) throw Error("export file '" + path_.string() + "': compression failed");
    write_raw(c->out.data(), c->out_size);
    entry_crc_ = static_cast<std::uint32_t>(crc32_combine(entry_crc_, c->crc, static_cast<z_off_t>(c->in.size())));
    entry_size_ += c->in.size();
    c->in.clear();
    const std::lock_guard lock(mutex_);
    free_.push_back(c);
  }
}

void ZipWriter::write_raw(const void* data, std::size_t size) {
  if (zipWriteInFileInZip(as_zip(zip_), data, static_cast<unsigned>(size)) != ZIP_OK) {
    throw Error("export file '" + path_.string() + "': cannot write (disk full?)");
  }
  written_ += size;
}

void ZipWriter::compress_loop() {
  z_stream z{};
  const bool ready = deflateInit2(&z, options_.level, Z_DEFLATED, -MAX_WBITS, DEF_MEM_LEVEL, options_.strategy) == Z_OK;
  for (;;) {
    Chunk* c = nullptr;
    {
      std::unique_lock lock(mutex_);
      work_ready_.wait(lock, [this] { return stopping_ || !work_.empty(); });
      if (work_.empty()) break;
      c = work_.front();
      work_.pop_front();
    }
    bool ok = ready && deflateReset(&z) == Z_OK;
    const auto* in = reinterpret_cast<const Bytef*>(c->in.data());
    c->crc = static_cast<std::uint32_t>(crc32_z(0L, in, c->in.size()));
    const std::size_t bound = deflateBound(&z, static_cast<uLong>(c->in.size())) + 64;
    if (c->out.size() < bound) c->out.resize(bound);
    z.next_in = const_cast<Bytef*>(in);
    z.avail_in = static_cast<uInt>(c->in.size());
    z.next_out = c->out.data();
    z.avail_out = static_cast<uInt>(c->out.size());
    // A sync flush ends the segment on a byte boundary, the stream left open.
    while (ok) {
      const int rc = deflate(&z, Z_SYNC_FLUSH);
      if (rc != Z_OK && rc != Z_BUF_ERROR) ok = false;
      if (z.avail_out != 0) break;
      const std::size_t used = c->out.size();
      c->out.resize(used + 65536);
      z.next_out = c->out.data() + used;
      z.avail_out = 65536;
    }
    c->out_size = c->out.size() - z.avail_out;
    {
      const std::lock_guard lock(mutex_);
      c->done = true;
      c->failed = !ok || z.avail_in != 0;
    }
    chunk_done_.notify_all();
  }
  deflateEnd(&z);
}

}  // namespace leadtime::server::exports
