#include "core/exr_io.h"
#include "core/file_paths.h"

#include <ImfChannelList.h>
#include <ImfFrameBuffer.h>
#include <ImfHeader.h>
#include <ImfInputFile.h>
#include <ImfOutputFile.h>
#include <ImfStdIO.h>
#include <fmt/format.h>

#include <exception>
#include <filesystem>
#include <fstream>

#include "core/atomic_file.h"

namespace umbra {

Status WriteExr(const std::string& path, const Image& image) {
  UMBRA_RETURN_IF_ERROR(image.Validate(path));
  return WriteFileAtomically(path, [&](const std::string& tmp) -> Status {
    // Our own stream: OpenEXR writes the line offset table in OutputFile's destructor, which swallows errors,
    // so a full disk shows only in the stream's state afterwards.
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    if (!out) return IoError(path + ": cannot create file");
    try {
      Imf::StdOFStream stream(out, tmp.c_str());
      Imf::Header header(image.width, image.height);
      header.channels().insert("Z", Imf::Channel(Imf::FLOAT));
      Imf::OutputFile file(stream, header);
      Imf::FrameBuffer fb;
      fb.insert("Z", Imf::Slice(Imf::FLOAT, reinterpret_cast<char*>(const_cast<float*>(image.pixels.data())),
                                sizeof(float), sizeof(float) * image.width));
      file.setFrameBuffer(fb);
      file.writePixels(image.height);
    } catch (const std::exception& e) {
      return IoError(fmt::format("{}: EXR write failed: {}", path, e.what()));
    }
    out.close();
    if (!out) return IoError(path + ": write failed (disk full?)");
    return Status::Ok();
  });
}

Result<Image> ReadExr(const std::string& path) {
  namespace fs = std::filesystem;
  std::error_code ec;
  if (!fs::exists(path, ec)) return NotFoundError(path + ": file not found");
  if (fs::is_directory(path, ec)) return FormatError(path + ": is a folder, not an EXR file");
  UMBRA_RETURN_IF_ERROR(CheckRegularFile(path));
  if (fs::file_size(path, ec) == 0) return FormatError(path + ": file is empty");
  try {
    Imf::InputFile file(path.c_str());
    const Imath::Box2i dw = file.header().dataWindow();
    const Imf::ChannelList& channels = file.header().channels();
    const char* name = channels.findChannel("Z") ? "Z" : (channels.findChannel("Y") ? "Y" : nullptr);
    if (!name) return FormatError(path + ": EXR has no 'Z' or 'Y' channel");
    Image image = Image::Zeros(dw.max.x - dw.min.x + 1, dw.max.y - dw.min.y + 1);
    if (image.width <= 0 || image.height <= 0) return FormatError(path + ": EXR data window is empty");
    char* base =
        reinterpret_cast<char*>(image.pixels.data()) -
        (static_cast<std::ptrdiff_t>(dw.min.x) + static_cast<std::ptrdiff_t>(dw.min.y) * image.width) *
            static_cast<std::ptrdiff_t>(sizeof(float));
    Imf::FrameBuffer fb;
    fb.insert(name, Imf::Slice(Imf::FLOAT, base, sizeof(float), sizeof(float) * image.width));
    file.setFrameBuffer(fb);
    file.readPixels(dw.min.y, dw.max.y);
    return image;
  } catch (const std::exception& e) {
    return FormatError(fmt::format("{}: not a readable EXR file ({})", path, e.what()));
  }
}

}  // namespace umbra
