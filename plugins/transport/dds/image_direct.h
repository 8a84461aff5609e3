// sensor_msgs/Image written straight from the SDK's image: the generated type's serializer takes
// an Image_ message, which would first need a copy of the frame's pixels (5 MB for the camera)
// out of the shared, read-only packet. ImageDirectPubSubType writes a DirectImage (a view of
// the SDK image and its stamp) with the very same CDR layout as Image_ (header, height, width,
// encoding, is_bigendian, step, data), and reads into Image_ as the generated type does, so it
// stands in for it under the same type name, for readers and writers alike.
#pragma once

#include <cstdint>
#include <string>

#include <fastcdr/Cdr.h>
#include <fastcdr/FastBuffer.h>
#include <roadwork/messages.h>
#include <roadwork/packet.h>

#include "sensor_msgs/msg/ImagePubSubTypes.h"

namespace roadwork::dds {

struct DirectImage {
  const Image* image = nullptr;
  Timestamp stamp = 0;
};

class ImageDirectPubSubType : public sensor_msgs::msg::dds_::Image_PubSubType {
 public:
  // Writes a DirectImage (every writer of this type in the project writes those).
  bool serialize(void* data, eprosima::fastrtps::rtps::SerializedPayload_t* payload) override {
    const DirectImage& d = *static_cast<const DirectImage*>(data);
    const Image& im = *d.image;
    eprosima::fastcdr::FastBuffer buffer(reinterpret_cast<char*>(payload->data), payload->max_size);
    eprosima::fastcdr::Cdr ser(buffer, eprosima::fastcdr::Cdr::DEFAULT_ENDIAN, eprosima::fastcdr::Cdr::DDS_CDR);
    payload->encapsulation = ser.endianness() == eprosima::fastcdr::Cdr::BIG_ENDIANNESS ? CDR_BE : CDR_LE;
    try {
      ser.serialize_encapsulation();
      ser << static_cast<std::int32_t>(d.stamp / 1000000000LL) << static_cast<std::uint32_t>(d.stamp % 1000000000LL);
      ser << im.frame_id.c_str();
      ser << static_cast<std::uint32_t>(im.height) << static_cast<std::uint32_t>(im.width);
      ser << im.encoding.c_str();
      ser << static_cast<std::uint8_t>(0);
      ser << static_cast<std::uint32_t>(im.step);
      ser << static_cast<std::uint32_t>(im.data.size());
      ser.serializeArray(im.data.data(), im.data.size());
    } catch (eprosima::fastcdr::exception::NotEnoughMemoryException&) {
      return false;
    }
    payload->length = static_cast<std::uint32_t>(ser.getSerializedDataLength());
    return true;
  }

  std::function<std::uint32_t()> getSerializedSizeProvider(void* data) override {
    const DirectImage& d = *static_cast<const DirectImage*>(data);
    // An upper bound: the fields with the most alignment padding each could take.
    const size_t n = 4 + 8 + (4 + d.image->frame_id.size() + 1 + 3) + 8 + (4 + d.image->encoding.size() + 1 + 3) + 4 +
                     4 + 4 + d.image->data.size() + 8;
    return [n]() { return static_cast<std::uint32_t>(n); };
  }
};

}  // namespace roadwork::dds
