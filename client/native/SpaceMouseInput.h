#pragma once
// 6-DoF input from a USB 3Dconnexion device through libusb: finds a known
// device (SpaceMouseReport.h) by vendor/product id, follows hot-plug (the
// libusb hotplug callback where the platform has it, else a rescan every two
// seconds), reads its HID interrupt reports on a thread of its own and keeps
// the latest axes and buttons. No device, no USB access or no permission is
// normal: the state stays at rest and status() says why.
#include <atomic>
#include <functional>
#include <mutex>
#include <string>
#include <thread>

#include "SpaceMouseReport.h"

namespace obscura::native {

class SpaceMouseInput {
  public:
    // onChange runs on the USB thread after each report; it must not block.
    explicit SpaceMouseInput(std::function<void()> onChange);
    ~SpaceMouseInput();
    SpaceMouseInput(const SpaceMouseInput&) = delete;
    SpaceMouseInput& operator=(const SpaceMouseInput&) = delete;

    SixDofState state() const;
    bool connected() const;
    // "SpaceNavigator connected", "no 3D mouse found", "no USB access: ...".
    std::string status() const;

  private:
    struct Usb;  // libusb handles, used by the USB thread only
    void run();
    void setStatus(std::string status, bool connected);

    std::function<void()> mOnChange;
    std::atomic<bool> mStop{false};
    mutable std::mutex mMutex;
    SixDofState mState;
    bool mConnected = false;
    std::string mStatus = "no 3D mouse found";
    std::thread mThread;

    friend struct SpaceMouseUsbAccess;
};

}  // namespace obscura::native
