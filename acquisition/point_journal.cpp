#include "acquisition/point_journal.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>
#include <zlib.h>

#include <fmt/format.h>
#include <cerrno>
#include <cstring>
#include <fstream>
#include <iterator>

#include "core/little_endian.h"

namespace umbra::acquisition {

namespace {

constexpr char kMagic[8] = {'U', 'M', 'B', 'R', 'A', 'J', 'N', 'L'};
constexpr std::uint32_t kVersion = 2;
constexpr std::uint32_t kPointMagic = 0x32544e50;  // "PNT2"
constexpr std::uint32_t kMaxBins = 1u << 24;
constexpr std::uint32_t kMaxHeader = 1u << 26;

std::uint32_t Crc(const std::string& bytes) {
  return static_cast<std::uint32_t>(
      crc32(0L, reinterpret_cast<const Bytef*>(bytes.data()), static_cast<uInt>(bytes.size())));
}

Status WriteAll(int fd, const std::string& bytes, const std::string& path) {
  size_t done = 0;
  while (done < bytes.size()) {
    const ssize_t n = ::write(fd, bytes.data() + done, bytes.size() - done);
    if (n < 0) {
      if (errno == EINTR) continue;
      return IoError(path + ": journal write failed: " + std::strerror(errno));
    }
    done += static_cast<size_t>(n);
  }
  if (::fsync(fd) != 0) return IoError(path + ": journal fsync failed: " + std::strerror(errno));
  return Status::Ok();
}

std::string EncodePoint(const JournalPoint& p) {
  std::string body;
  AppendLittleEndian(&body, p.step);
  AppendLittleEndian(&body, p.measurement);
  AppendLittleEndian(&body, p.repeat);
  AppendLittleEndian(&body, static_cast<std::uint32_t>(p.counts.size()));
  AppendLittleEndian(&body, p.photons);
  AppendLittleEndian(&body, p.raw_records);
  for (std::uint32_t c : p.counts) AppendLittleEndian(&body, c);
  std::string record;
  AppendLittleEndian(&record, kPointMagic);
  record += body;
  AppendLittleEndian(&record, Crc(body));
  return record;
}

// Parses the header; returns the offset of the first point record.
Result<size_t> ParseHeader(const std::string& bytes, const std::string& path, nlohmann::json* header) {
  size_t pos = 0;
  if (bytes.size() < sizeof(kMagic) || std::memcmp(bytes.data(), kMagic, sizeof(kMagic)) != 0)
    return FormatError(path + ": not an Umbra scan journal (bad magic)");
  pos = sizeof(kMagic);
  std::uint32_t version = 0, n = 0, crc = 0;
  if (!ReadLittleEndian(bytes, &pos, &version) || !ReadLittleEndian(bytes, &pos, &n))
    return FormatError(path + ": journal header truncated");
  if (version != kVersion)
    return FormatError(
        fmt::format("{}: journal version {} is not this build's ({}); finish that scan with "
                    "the Umbra that started it",
                    path, version, kVersion));
  if (n > kMaxHeader || pos + n + 4 > bytes.size()) return FormatError(path + ": journal header truncated");
  const std::string text = bytes.substr(pos, n);
  pos += n;
  ReadLittleEndian(bytes, &pos, &crc);
  if (crc != Crc(text)) return FormatError(path + ": journal header is corrupt (CRC mismatch)");
  *header = nlohmann::json::parse(text, nullptr, false);
  if (header->is_discarded()) return FormatError(path + ": journal header is not JSON");
  return pos;
}

// Reads complete, intact point records from `pos`; sets `*good_end` to the end of the last good one.
std::vector<JournalPoint> ParsePoints(const std::string& bytes, size_t pos, size_t* good_end) {
  std::vector<JournalPoint> points;
  *good_end = pos;
  while (true) {
    size_t p = pos;
    std::uint32_t magic = 0, bins = 0, crc = 0;
    JournalPoint pt;
    if (!ReadLittleEndian(bytes, &p, &magic) || magic != kPointMagic) break;
    const size_t body_start = p;
    if (!ReadLittleEndian(bytes, &p, &pt.step) || !ReadLittleEndian(bytes, &p, &pt.measurement) ||
        !ReadLittleEndian(bytes, &p, &pt.repeat) || !ReadLittleEndian(bytes, &p, &bins) ||
        !ReadLittleEndian(bytes, &p, &pt.photons) || !ReadLittleEndian(bytes, &p, &pt.raw_records) ||
        bins > kMaxBins)
      break;
    if (p + bins * sizeof(std::uint32_t) + 4 > bytes.size()) break;
    pt.counts.resize(bins);
    for (std::uint32_t& c : pt.counts) ReadLittleEndian(bytes, &p, &c);
    const std::string body = bytes.substr(body_start, p - body_start);
    ReadLittleEndian(bytes, &p, &crc);
    if (crc != Crc(body)) break;
    points.push_back(std::move(pt));
    pos = p;
    *good_end = p;
  }
  return points;
}

Result<std::string> Slurp(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return NotFoundError(path + ": cannot open journal");
  return std::string(std::istreambuf_iterator<char>(in), {});
}

}  // namespace

PointJournal::PointJournal(std::string path, int fd, nlohmann::json header, std::vector<JournalPoint> points)
    : path_(std::move(path)), fd_(fd), header_(std::move(header)), points_(std::move(points)) {}

PointJournal::PointJournal(PointJournal&& o) noexcept
    : path_(std::move(o.path_)), fd_(o.fd_), header_(std::move(o.header_)), points_(std::move(o.points_)) {
  o.fd_ = -1;
}

PointJournal& PointJournal::operator=(PointJournal&& o) noexcept {
  if (this != &o) {
    if (fd_ >= 0) ::close(fd_);
    path_ = std::move(o.path_);
    fd_ = o.fd_;
    header_ = std::move(o.header_);
    points_ = std::move(o.points_);
    o.fd_ = -1;
  }
  return *this;
}

PointJournal::~PointJournal() {
  if (fd_ >= 0) ::close(fd_);
}

Result<PointJournal> PointJournal::Create(const std::string& path, const nlohmann::json& header) {
  const int fd = ::open(path.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0644);
  if (fd < 0) {
    if (errno == EEXIST)
      return InvalidArgumentError(path + ": a scan journal already exists (use --resume, or remove it)");
    return IoError(path + ": cannot create journal: " + std::strerror(errno));
  }
  const std::string text = header.dump();
  std::string bytes(kMagic, sizeof(kMagic));
  AppendLittleEndian(&bytes, kVersion);
  AppendLittleEndian(&bytes, static_cast<std::uint32_t>(text.size()));
  bytes += text;
  AppendLittleEndian(&bytes, Crc(text));
  Status s = WriteAll(fd, bytes, path);
  if (!s.ok()) {
    ::close(fd);
    ::unlink(path.c_str());
    return s;
  }
  return PointJournal(path, fd, header, {});
}

Result<std::vector<JournalPoint>> PointJournal::ReadPoints(const std::string& path, nlohmann::json* header) {
  UMBRA_ASSIGN_OR_RETURN(const std::string bytes, Slurp(path));
  UMBRA_ASSIGN_OR_RETURN(const size_t start, ParseHeader(bytes, path, header));
  size_t good_end = 0;
  return ParsePoints(bytes, start, &good_end);
}

Result<PointJournal> PointJournal::Resume(const std::string& path, const nlohmann::json& expected_header) {
  UMBRA_ASSIGN_OR_RETURN(const std::string bytes, Slurp(path));
  nlohmann::json header;
  UMBRA_ASSIGN_OR_RETURN(const size_t start, ParseHeader(bytes, path, &header));
  if (header != expected_header)
    return InvalidArgumentError(path + ": the journal belongs to a different scan (plan or set-up changed)");
  size_t good_end = 0;
  std::vector<JournalPoint> points = ParsePoints(bytes, start, &good_end);
  const int fd = ::open(path.c_str(), O_WRONLY | O_CLOEXEC);
  if (fd < 0) return IoError(path + ": cannot open journal for appending: " + std::strerror(errno));
  // Drop the partial point that was being written when the scan stopped.
  if (::ftruncate(fd, static_cast<off_t>(good_end)) != 0 || ::lseek(fd, 0, SEEK_END) < 0 ||
      ::fsync(fd) != 0) {
    ::close(fd);
    return IoError(path + ": cannot truncate the journal's partial point: " + std::strerror(errno));
  }
  return PointJournal(path, fd, std::move(header), std::move(points));
}

Status PointJournal::Append(const JournalPoint& point) {
  if (fd_ < 0) return InternalError(path_ + ": journal is not open");
  UMBRA_RETURN_IF_ERROR(WriteAll(fd_, EncodePoint(point), path_));
  points_.push_back(point);
  return Status::Ok();
}

}  // namespace umbra::acquisition
