// Decoding: every encoding, and a clear reason for bytes that do not fit the declared frame.
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>

#include "datethin/vision/frame.hpp"

namespace dv = datethin::vision;

namespace {
cv::Mat test_image() {
  cv::Mat m(48, 64, CV_8UC3);
  cv::randu(m, cv::Scalar::all(0), cv::Scalar::all(255));
  return m;
}
std::vector<std::uint8_t> bytes_of(const cv::Mat& m) {
  return {m.data, m.data + m.total() * m.elemSize()};
}
std::vector<std::uint8_t> encoded(const cv::Mat& m, const char* ext) {
  std::vector<std::uint8_t> out;
  cv::imencode(ext, m, out);
  return out;
}
}  // namespace

TEST(VisionFrame, Bgr8RoundTripsExactly) {
  const cv::Mat m = test_image();
  const auto bytes = bytes_of(m);
  const auto d = dv::decode_frame({bytes, 64, 48, dv::Encoding::bgr8});
  ASSERT_TRUE(d.ok()) << d.error;
  EXPECT_EQ(cv::norm(d.bgr, m, cv::NORM_INF), 0.0);
  EXPECT_FALSE(d.was_mono);
}

TEST(VisionFrame, Bgr8IsCopiedUnlessBorrowingIsAsked) {
  const cv::Mat m = test_image();
  const auto bytes = bytes_of(m);
  const auto copied = dv::decode_frame({bytes, 64, 48, dv::Encoding::bgr8});
  EXPECT_FALSE(copied.borrowed);
  EXPECT_NE(copied.bgr.data, bytes.data());
  const auto borrowed =
      dv::decode_frame({bytes, 64, 48, dv::Encoding::bgr8}, {}, dv::PixelOwnership::borrow);
  ASSERT_TRUE(borrowed.ok()) << borrowed.error;
  EXPECT_TRUE(borrowed.borrowed);
  EXPECT_EQ(borrowed.bgr.data, bytes.data());
  EXPECT_EQ(cv::norm(borrowed.bgr, m, cv::NORM_INF), 0.0);
  // Other encodings are converted, so they own their pixels whatever was asked.
  const cv::Mat g(48, 64, CV_8UC1, cv::Scalar(9));
  const auto grey = bytes_of(g);
  EXPECT_FALSE(dv::decode_frame({grey, 64, 48, dv::Encoding::mono8}, {}, dv::PixelOwnership::borrow)
                   .borrowed);
}

TEST(VisionFrame, Mono8ExpandsToThreeChannels) {
  cv::Mat g(48, 64, CV_8UC1, cv::Scalar(77));
  const auto bytes = bytes_of(g);
  const auto d = dv::decode_frame({bytes, 64, 48, dv::Encoding::mono8});
  ASSERT_TRUE(d.ok()) << d.error;
  EXPECT_EQ(d.bgr.type(), CV_8UC3);
  EXPECT_TRUE(d.was_mono);
  EXPECT_EQ(d.bgr.at<cv::Vec3b>(10, 10), cv::Vec3b(77, 77, 77));
}

TEST(VisionFrame, PngIsLosslessAndJpegClose) {
  const cv::Mat m = test_image();
  const auto png = encoded(m, ".png");
  const auto d = dv::decode_frame({png, 64, 48, dv::Encoding::png});
  ASSERT_TRUE(d.ok()) << d.error;
  EXPECT_EQ(cv::norm(d.bgr, m, cv::NORM_INF), 0.0);
  cv::Mat smooth(48, 64, CV_8UC3, cv::Scalar(40, 120, 200));
  const auto jpg = encoded(smooth, ".jpg");
  const auto j = dv::decode_frame({jpg, 64, 48, dv::Encoding::jpeg});
  ASSERT_TRUE(j.ok()) << j.error;
  EXPECT_LT(cv::norm(j.bgr, smooth, cv::NORM_INF), 8.0);
}

TEST(VisionFrame, WrongByteCountNamesBothCounts) {
  const auto bytes = bytes_of(test_image());
  const auto d =
      dv::decode_frame({std::span(bytes).first(bytes.size() - 1), 64, 48, dv::Encoding::bgr8});
  EXPECT_FALSE(d.ok());
  EXPECT_THAT(d.error, testing::HasSubstr("9216"));
  EXPECT_THAT(d.error, testing::HasSubstr("9215"));
}

TEST(VisionFrame, TruncatedPngDoesNotDecode) {
  const auto png = encoded(test_image(), ".png");
  const auto d =
      dv::decode_frame({std::span(png).first(png.size() / 2), 64, 48, dv::Encoding::png});
  EXPECT_FALSE(d.ok());
  EXPECT_THAT(d.error, testing::HasSubstr("does not decode"));
}

TEST(VisionFrame, PngOfAnotherSizeIsRefused) {
  const auto png = encoded(test_image(), ".png");
  const auto d = dv::decode_frame({png, 640, 480, dv::Encoding::png});
  EXPECT_FALSE(d.ok());
  EXPECT_THAT(d.error, testing::HasSubstr("64x48"));
}

TEST(VisionFrame, MislabelledAndEmptyAndImpossibleSizes) {
  const auto png = encoded(test_image(), ".png");
  EXPECT_THAT(dv::decode_frame({png, 64, 48, dv::Encoding::jpeg}).error,
              testing::HasSubstr("signature"));
  EXPECT_THAT(dv::decode_frame({{}, 64, 48, dv::Encoding::png}).error,
              testing::HasSubstr("no bytes"));
  EXPECT_THAT(dv::decode_frame({png, 0, 48, dv::Encoding::png}).error,
              testing::HasSubstr("impossible frame size"));
  EXPECT_THAT(dv::decode_frame({png, 100000, 48, dv::Encoding::bgr8}).error,
              testing::HasSubstr("impossible frame size"));
  std::vector<std::uint8_t> garbage(200, 0xAB);
  garbage[0] = 0xFF;
  garbage[1] = 0xD8;
  garbage[2] = 0xFF;
  EXPECT_FALSE(dv::decode_frame({garbage, 64, 48, dv::Encoding::jpeg}).ok());
}

TEST(VisionFrame, IntrinsicsChecks) {
  EXPECT_EQ(dv::check_intrinsics({500, 500, 319.5, 239.5, {}}, 640, 480), "");
  EXPECT_NE(dv::check_intrinsics({0, 500, 319.5, 239.5, {}}, 640, 480), "");
  EXPECT_NE(dv::check_intrinsics({std::nan(""), 500, 319.5, 239.5, {}}, 640, 480), "");
  EXPECT_NE(dv::check_intrinsics({500, 500, 1e6, 239.5, {}}, 640, 480), "");
}

TEST(VisionFrame, PngHeaderClaimingAHugeImageIsRefusedBeforeDecoding) {
  auto png = encoded(test_image(), ".png");
  // IHDR width (bytes 16..19, big-endian) patched to 40000: a small file asking for gigabytes.
  png[16] = 0x00;
  png[17] = 0x00;
  png[18] = 0x9C;
  png[19] = 0x40;
  const auto d = dv::decode_frame({png, 64, 48, dv::Encoding::png});
  EXPECT_FALSE(d.ok());
  EXPECT_THAT(d.error, testing::HasSubstr("header says 40000x48"));
}

TEST(VisionFrame, JpegHeaderClaimingAHugeImageIsRefusedBeforeDecoding) {
  // A 32x32 JPEG whose SOF0 says 32768 x 32768: OpenCV allocated the 3 GB image before finding the
  // data missing (reproduced with fuzz/frame_perception, which stopped with out-of-memory).
  cv::Mat smooth(48, 64, CV_8UC3, cv::Scalar(40, 120, 200));
  auto jpg = encoded(smooth, ".jpg");
  std::size_t sof = 2;
  while (sof + 9 < jpg.size() && !(jpg[sof] == 0xFF && jpg[sof + 1] == 0xC0)) ++sof;
  ASSERT_LT(sof + 9, jpg.size()) << "no SOF0 in OpenCV's JPEG";
  EXPECT_EQ(jpg[sof + 5] * 256 + jpg[sof + 6], 48);  // height
  EXPECT_EQ(jpg[sof + 7] * 256 + jpg[sof + 8], 64);  // width
  for (const std::size_t i : {sof + 5, sof + 7}) {
    jpg[i] = 0x80;
    jpg[i + 1] = 0x00;
  }
  const auto d = dv::decode_frame({jpg, 64, 48, dv::Encoding::jpeg});
  EXPECT_FALSE(d.ok());
  EXPECT_THAT(d.error, testing::HasSubstr("jpeg frame header says 32768x32768, declared 64x48"))
      << d.error;
}

TEST(VisionFrame, JpegWithoutAFrameHeaderIsRefused) {
  // SOI, then straight into scan data: nothing says how big the image is.
  const std::vector<std::uint8_t> bytes{0xFF, 0xD8, 0xFF, 0xDA, 0x00, 0x08, 1,
                                        2,    3,    4,    5,    6,    0xFF, 0xD9};
  const auto d = dv::decode_frame({bytes, 64, 48, dv::Encoding::jpeg});
  EXPECT_THAT(d.error, testing::HasSubstr("jpeg frame does not decode (14 bytes, no SOF header)"));
  // A truncated JPEG that still has its SOF: libjpeg would fill the missing scan with grey.
  cv::Mat smooth(48, 64, CV_8UC3, cv::Scalar(40, 120, 200));
  const auto jpg = encoded(smooth, ".jpg");
  const auto t =
      dv::decode_frame({std::span(jpg).first(jpg.size() / 3), 64, 48, dv::Encoding::jpeg});
  EXPECT_THAT(t.error, testing::HasSubstr("jpeg frame is truncated"));
}
