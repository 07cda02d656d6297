#include "datethin/dds/in_place.hpp"

#include "cdr.hpp"
#include "datethin/dds/error.hpp"

#include <dds/ddsc/dds_opcodes.h>
#include <dds/ddsi/ddsi_cdrstream.h>

#include <algorithm>
#include <cstring>
#include <memory>
#include <optional>

namespace datethin::dds {
namespace {

// One past the last op word that reading from `start` touches (its RTS, and the subroutines of
// its nested structs); nullopt for an op this walker does not know, which leaves in-place takes
// off. It knows what the generated ops of CameraFrame and its nested types use.
std::optional<std::size_t> ops_end(const std::uint32_t* ops, std::size_t start, int depth) {
  if (depth > 8) return std::nullopt;
  std::size_t end = start;
  for (std::size_t i = start;;) {
    const std::uint32_t op = ops[i];
    if (DDS_OP(op) == DDS_OP_RTS) return std::max(end, i + 1);
    if (DDS_OP(op) != DDS_OP_ADR) return std::nullopt;
    switch (DDS_OP_TYPE(op)) {
      case DDS_OP_VAL_1BY:
      case DDS_OP_VAL_2BY:
      case DDS_OP_VAL_4BY:
      case DDS_OP_VAL_8BY:
      case DDS_OP_VAL_BLN:
        i += 2;
        break;  // op, offset
      case DDS_OP_VAL_BST:
      case DDS_OP_VAL_ENU:
        i += 3;
        break;  // op, offset, bound or largest value
      case DDS_OP_VAL_ARR:
      case DDS_OP_VAL_BSQ:
        switch (DDS_OP_SUBTYPE(op)) {
          case DDS_OP_VAL_1BY:
          case DDS_OP_VAL_2BY:
          case DDS_OP_VAL_4BY:
          case DDS_OP_VAL_8BY:
          case DDS_OP_VAL_BLN:
            i += 3;
            break;  // op, offset, count or bound
          default:
            return std::nullopt;
        }
        break;
      case DDS_OP_VAL_EXT: {
        // op, offset, (instruction length << 16) + jump to the nested struct's ops from here
        if ((op & DDS_OP_FLAG_EXT) != 0 || DDS_OP_ADR_JMP(ops[i + 2]) != 3) return std::nullopt;
        const auto nested = ops_end(
            ops,
            static_cast<std::size_t>(static_cast<std::ptrdiff_t>(i) + DDS_OP_ADR_JSR(ops[i + 2])),
            depth + 1);
        if (!nested) return std::nullopt;
        end = std::max(end, *nested);
        i += 3;
        break;
      }
      default:
        return std::nullopt;
    }
  }
}

// CameraFrame's ops with `pixels` cut off: a copy of every word reading touches, the pixels
// instruction (the last of the top-level struct) replaced by its return.
struct HeadOps {
  std::vector<std::uint32_t> ops;  // empty: in-place takes off
};

HeadOps make_head_ops() {
  const std::uint32_t* ops = datethin_CameraFrame_desc.m_ops;
  const auto end = ops_end(ops, 0, 0);
  if (!end) return {};
  // The top level: find the pixels instruction, and check it is the last before the RTS.
  constexpr std::uint32_t pixels_op = static_cast<std::uint32_t>(DDS_OP_ADR) |
                                      static_cast<std::uint32_t>(DDS_OP_TYPE_BSQ) |
                                      static_cast<std::uint32_t>(DDS_OP_SUBTYPE_1BY);
  for (std::size_t i = 0; i + 3 < *end; ++i) {
    if (ops[i] == pixels_op && ops[i + 1] == offsetof(datethin_CameraFrame, pixels) &&
        DDS_OP(ops[i + 3]) == DDS_OP_RTS) {
      HeadOps head{std::vector<std::uint32_t>(ops, ops + *end)};
      head.ops[i] = DDS_OP_RTS;
      return head;
    }
  }
  return {};
}

const HeadOps& head_ops() {
  static const HeadOps head = make_head_ops();
  return head;
}

// The serialized form a borrowed sample points into: a contiguous view of its bytes, which holds
// a reference of its own to the form (ddsi_serdata_to_ser_ref) until the sample holding it goes.
struct SerializedForm {
  SerializedForm(ddsi_serdata* sample, std::uint32_t size)
      : viewed(ddsi_serdata_to_ser_ref(sample, 0, size, &bytes)) {}
  ~SerializedForm() { ddsi_serdata_to_ser_unref(viewed, &bytes); }
  SerializedForm(const SerializedForm&) = delete;
  SerializedForm& operator=(const SerializedForm&) = delete;
  ddsrt_iovec_t bytes{};
  ddsi_serdata* viewed;
};

// Reads `taken` into `out` with the pixels borrowed; false (`out` untouched but for fields the
// normal read overwrites) when the sample does not lend itself.
bool read_in_place(ddsi_serdata* taken, Received<datethin_CameraFrame>& out) {
  const HeadOps& head = head_ops();
  if (head.ops.empty() || !out.info.valid_data || taken == nullptr) return false;
  const std::uint32_t size = ddsi_serdata_size(taken);
  if (size <= 8) return false;
  auto form = std::make_shared<SerializedForm>(taken, size);
  const auto* bytes = static_cast<const std::uint8_t*>(form->bytes.iov_base);
  if (form->bytes.iov_len != size || std::memcmp(bytes, detail::kCdrLe, 2) != 0) return false;
  // Read only: a little-endian form on a little-endian machine is never byte-swapped in place.
  char* body = const_cast<char*>(reinterpret_cast<const char*>(bytes + 4));
  const std::uint32_t body_size = size - 4 - (bytes[3] & 0x3U);
  // Cyclone validated the sample on receipt; validated again (no copy, no swap) so that no bound
  // is taken on trust before the pixels are located from it.
  std::uint32_t offset = 0;
  if (dds_stream_normalize_data(body, &offset, body_size, false, detail::kXcdr1,
                                datethin_CameraFrame_desc.m_ops) == nullptr) {
    return false;
  }
  dds_istream_t is;
  dds_istream_init(&is, body_size, body, detail::kXcdr1);
  (void)dds_stream_read(&is, reinterpret_cast<char*>(out.data.get()), head.ops.data());
  const std::uint32_t length_at = (is.m_index + 3U) & ~3U;  // the sequence's length, 4-aligned
  dds_istream_fini(&is);
  if (length_at + 4 > body_size) return false;
  std::uint32_t length = 0;
  std::memcpy(&length, body + length_at, sizeof length);
  if (length != body_size - length_at - 4) return false;  // the pixels do not close the form
  borrow(out.data->pixels, reinterpret_cast<std::uint8_t*>(body + length_at + 4), length);
  out.data.keep_alive(std::move(form));
  return true;
}

}  // namespace

bool camera_frames_borrow_pixels() {
  return !head_ops().ops.empty();
}

std::vector<Received<datethin_CameraFrame>> take_frames_in_place(dds_entity_t reader,
                                                                 std::size_t max) {
  std::vector<ddsi_serdata*> data(max, nullptr);
  std::vector<dds_sample_info_t> infos(max);
  const dds_return_t n = dds_takecdr(reader, data.data(), static_cast<std::uint32_t>(max),
                                     infos.data(), DDS_ANY_STATE);
  std::vector<detail::SerdataRef> taken;
  taken.reserve(n > 0 ? static_cast<std::size_t>(n) : 0);
  for (dds_return_t i = 0; i < n; ++i) taken.emplace_back(data[static_cast<std::size_t>(i)]);
  check(n, "take");
  std::vector<Received<datethin_CameraFrame>> out(static_cast<std::size_t>(n));
  for (std::size_t i = 0; i < out.size(); ++i) {
    out[i].info = infos[i];
    if (!infos[i].valid_data) {
      // An instance-state notification: its serialized form is Cyclone's untyped key, which only
      // the reader's type can read; the instance's key fields come from the reader instead, as
      // dds_take gives them.
      (void)dds_instance_get_key(reader, infos[i].instance_handle, out[i].data.get());
      continue;
    }
    if (read_in_place(taken[i].get(), out[i])) continue;
    // A form that does not lend itself (not little-endian CDR, pixels not last): copied.
    if (taken[i].get() == nullptr ||
        !ddsi_serdata_to_sample(taken[i].get(), out[i].data.get(), nullptr, nullptr)) {
      throw Error("take CameraFrame: a sample that does not deserialize", DDS_RETCODE_ERROR);
    }
  }
  return out;
}

}  // namespace datethin::dds
