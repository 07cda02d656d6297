#include "frame_source.hpp"

#include <algorithm>
#include <cctype>
#include <fstream>
#include <iterator>
#include <set>
#include <stdexcept>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>

namespace datethin::live {
namespace {

constexpr int kBgr8 = 0;
constexpr int kMono8 = 1;
constexpr int kPng = 2;
constexpr int kJpeg = 3;

std::string lower(std::string s) {
  std::transform(s.begin(), s.end(), s.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return s;
}

class ImageDirectory final : public FrameSource {
 public:
  ImageDirectory(std::filesystem::path dir, std::vector<std::filesystem::path> files,
                 WireEncoding encoding)
      : dir_(std::move(dir)), files_(std::move(files)), encoding_(encoding) {}

  std::optional<CapturedFrame> next() override {
    while (next_ < files_.size()) {
      const std::filesystem::path& path = files_[next_++];
      std::ifstream in(path, std::ios::binary);
      std::vector<std::uint8_t> bytes((std::istreambuf_iterator<char>(in)),
                                      std::istreambuf_iterator<char>());
      if (!in.good() && !in.eof()) {
        skipped.push_back(path.filename().string() + ": cannot be read");
        continue;
      }
      const cv::Mat image = bytes.empty() ? cv::Mat() : cv::imdecode(bytes, cv::IMREAD_COLOR);
      if (image.empty()) {
        skipped.push_back(path.filename().string() + ": does not decode as an image");
        continue;
      }
      const std::string ext = lower(path.extension().string());
      const bool png = ext == ".png";
      const bool jpeg = ext == ".jpg" || ext == ".jpeg";
      if (encoding_ == WireEncoding::as_file && (png || jpeg)) {
        CapturedFrame frame;
        frame.bytes = std::move(bytes);
        frame.encoding = png ? kPng : kJpeg;
        frame.width_px = image.cols;
        frame.height_px = image.rows;
        frame.origin = path.filename().string();
        return frame;
      }
      return encode_frame(image, encoding_, path.filename().string());
    }
    return std::nullopt;
  }
  [[nodiscard]] std::string describe() const override {
    return "directory " + dir_.string() + " (" + std::to_string(files_.size()) + " image files)";
  }

 private:
  std::filesystem::path dir_;
  std::vector<std::filesystem::path> files_;
  WireEncoding encoding_;
  std::size_t next_{0};
};

class Capture final : public FrameSource {
 public:
  Capture(std::string what, cv::VideoCapture capture, WireEncoding encoding)
      : what_(std::move(what)), capture_(std::move(capture)), encoding_(encoding) {}

  std::optional<CapturedFrame> next() override {
    cv::Mat image;
    if (!capture_.read(image) || image.empty()) return std::nullopt;
    ++count_;
    if (image.type() == CV_8UC1) cv::cvtColor(image, image, cv::COLOR_GRAY2BGR);
    if (image.type() != CV_8UC3) {
      skipped.push_back("frame " + std::to_string(count_) + ": not an 8-bit colour or grey image");
      return next();
    }
    return encode_frame(image, encoding_, "frame " + std::to_string(count_));
  }
  [[nodiscard]] std::string describe() const override { return what_; }

 private:
  std::string what_;
  cv::VideoCapture capture_;
  WireEncoding encoding_;
  std::uint64_t count_{0};
};

}  // namespace

std::optional<WireEncoding> wire_encoding_from_string(const std::string& name) {
  if (name == "file") return WireEncoding::as_file;
  if (name == "bgr8") return WireEncoding::bgr8;
  if (name == "mono8") return WireEncoding::mono8;
  if (name == "png") return WireEncoding::png;
  if (name == "jpeg") return WireEncoding::jpeg;
  return std::nullopt;
}

CapturedFrame encode_frame(const cv::Mat& bgr, WireEncoding encoding, std::string origin) {
  CV_Assert(bgr.type() == CV_8UC3);
  CapturedFrame frame;
  frame.width_px = bgr.cols;
  frame.height_px = bgr.rows;
  frame.origin = std::move(origin);
  switch (encoding) {
    case WireEncoding::png:
    case WireEncoding::jpeg:
      frame.encoding = encoding == WireEncoding::png ? kPng : kJpeg;
      if (!cv::imencode(encoding == WireEncoding::png ? ".png" : ".jpg", bgr, frame.bytes)) {
        throw std::runtime_error(frame.origin + ": OpenCV could not encode the frame");
      }
      return frame;
    case WireEncoding::mono8: {
      cv::Mat grey;
      cv::cvtColor(bgr, grey, cv::COLOR_BGR2GRAY);
      frame.encoding = kMono8;
      frame.bytes.assign(grey.datastart, grey.dataend);
      return frame;
    }
    case WireEncoding::as_file:
    case WireEncoding::bgr8:
      break;
  }
  const cv::Mat continuous = bgr.isContinuous() ? bgr : bgr.clone();
  frame.encoding = kBgr8;
  frame.bytes.assign(continuous.datastart, continuous.dataend);
  return frame;
}

std::unique_ptr<FrameSource> open_image_directory(const std::filesystem::path& dir,
                                                  WireEncoding encoding) {
  static const std::set<std::string> kImageExtensions = {".png",  ".jpg", ".jpeg", ".bmp", ".tif",
                                                         ".tiff", ".ppm", ".pgm",  ".pnm", ".webp"};
  std::error_code ec;
  if (!std::filesystem::is_directory(dir, ec))
    throw std::runtime_error(dir.string() + " is not a directory");
  std::vector<std::filesystem::path> files;
  for (const auto& entry : std::filesystem::directory_iterator(dir, ec)) {
    if (entry.is_regular_file() &&
        kImageExtensions.contains(lower(entry.path().extension().string()))) {
      files.push_back(entry.path());
    }
  }
  if (ec) throw std::runtime_error(dir.string() + ": " + ec.message());
  if (files.empty())
    throw std::runtime_error(dir.string() +
                             " holds no image files (png, jpg, bmp, tif, ppm, webp)");
  std::sort(files.begin(), files.end());
  return std::make_unique<ImageDirectory>(dir, std::move(files), encoding);
}

std::unique_ptr<FrameSource> open_video(const std::string& path, WireEncoding encoding) {
  if (!std::filesystem::is_regular_file(path))
    throw std::runtime_error("video file " + path + " does not exist");
  cv::VideoCapture capture(path);
  if (!capture.isOpened()) throw std::runtime_error("OpenCV cannot open the video file " + path);
  return std::make_unique<Capture>("video " + path, std::move(capture), encoding);
}

std::unique_ptr<FrameSource> open_device(const std::string& device, WireEncoding encoding) {
  cv::VideoCapture capture;
  const bool is_index = !device.empty() && device.size() <= 4 &&
                        std::all_of(device.begin(), device.end(),
                                    [](unsigned char c) { return std::isdigit(c) != 0; });
  if (is_index) {
    capture.open(std::stoi(device));
  } else {
    capture.open(device);
  }
  if (!capture.isOpened())
    throw std::runtime_error("OpenCV cannot open the camera device " + device);
  return std::make_unique<Capture>("camera " + device, std::move(capture), encoding);
}

}  // namespace datethin::live
