// A connection's send queue (obscura/net/OutgoingQueue.h): what a peer that
// does not read can make the server hold.
#include "obscura/net/OutgoingQueue.h"

#include <gtest/gtest.h>

namespace obscura {
namespace {

OutgoingQueue::Message text(std::size_t bytes) {
    return {std::make_shared<const std::string>(bytes, 't'), nullptr, 0};
}

OutgoingQueue::Message frame(FrameSlot slot, std::size_t bytes) {
    return {nullptr, std::make_shared<const std::vector<std::uint8_t>>(bytes, 0), slot};
}

TEST(OutgoingQueue, WaitingFramesAreDroppedFirstAndTheFrontIsKept) {
    OutgoingQueue queue(100);
    std::vector<FrameSlot> dropped;
    ASSERT_EQ(queue.push(frame(1, 40), dropped), OutgoingQueue::Push::Queued);  // being written
    ASSERT_EQ(queue.push(frame(2, 40), dropped), OutgoingQueue::Push::Queued);
    ASSERT_EQ(queue.push(text(10), dropped), OutgoingQueue::Push::Queued);
    EXPECT_TRUE(dropped.empty());
    // 90 + 30 > 100: frame 2 waits behind the front and is stale.
    ASSERT_EQ(queue.push(frame(3, 30), dropped), OutgoingQueue::Push::Queued);
    EXPECT_EQ(dropped, std::vector<FrameSlot>{2});
    ASSERT_EQ(queue.size(), 3u);
    EXPECT_EQ(queue.front().slot, 1u);
    queue.pop();
    EXPECT_TRUE(queue.front().text);
    queue.pop();
    EXPECT_EQ(queue.front().slot, 3u);
}

TEST(OutgoingQueue, TextIsNeverDroppedButTextAloneOverTheCapIsRefused) {
    OutgoingQueue queue(100);
    std::vector<FrameSlot> dropped;
    ASSERT_EQ(queue.push(text(60), dropped), OutgoingQueue::Push::Queued);
    ASSERT_EQ(queue.push(frame(7, 30), dropped), OutgoingQueue::Push::Queued);
    // The frame behind the text goes to make room, the text stays; 60 + 50
    // bytes of text are over the cap even so.
    EXPECT_EQ(queue.push(text(50), dropped), OutgoingQueue::Push::OverCap);
    EXPECT_EQ(dropped, std::vector<FrameSlot>{7});
    EXPECT_EQ(queue.size(), 1u);
    EXPECT_EQ(queue.push(text(40), dropped), OutgoingQueue::Push::Queued);
}

TEST(OutgoingQueue, PoppingGivesTheBytesBack) {
    OutgoingQueue queue(100);
    std::vector<FrameSlot> dropped;
    for (FrameSlot id = 1; id <= 10; ++id) {
        ASSERT_EQ(queue.push(frame(id, 90), dropped), OutgoingQueue::Push::Queued);
        queue.pop();
    }
    EXPECT_TRUE(dropped.empty());
    EXPECT_TRUE(queue.empty());
}

}  // namespace
}  // namespace obscura
