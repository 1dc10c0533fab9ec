// The host's wire-protocol receiver: arbitrary bytes through FrameReceiver (COBS, length, CRC)
// and every message's unpack, the sequence tracker and the loss window.
#include <cstdint>

#include "ctr/haptics/protocol.h"

using namespace ctr::haptics::wire;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  FrameReceiver rx;
  SequenceTracker seq;
  rx.feed(data, size, [&](const Frame& f) {
    seq.observe(f.seq);
    Hello h;
    HelloAck a;
    Arm arm;
    Force force;
    State s;
    Heartbeat hb;
    Error e;
    unpack(f, h);
    unpack(f, a);
    unpack(f, arm);
    unpack(f, force);
    unpack(f, s);
    unpack(f, hb);
    unpack(f, e);
  });
  // And the decoder alone on the raw bytes (no delimiter handling).
  Frame out;
  decodeFrame(data, size, out);
  return 0;
}
