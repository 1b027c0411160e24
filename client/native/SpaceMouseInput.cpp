#include "SpaceMouseInput.h"

#include <array>
#include <chrono>
#include <cstdio>
#include <vector>

#include <libusb.h>

namespace obscura::native {

// The USB thread's state. Plain struct: every member is touched only by
// SpaceMouseInput::run() and the libusb callbacks it dispatches.
struct SpaceMouseInput::Usb {
    SpaceMouseInput* owner = nullptr;
    libusb_context* context = nullptr;
    libusb_device_handle* handle = nullptr;
    libusb_transfer* transfer = nullptr;
    int interfaceNumber = -1;
    bool transferActive = false;
    bool deviceGone = false;
    std::string deviceName;
    std::vector<libusb_device*> arrived;  // referenced, from the hotplug callback
    std::array<libusb_hotplug_callback_handle, 2> hotplug{};
    int hotplugCount = 0;
    std::array<std::uint8_t, 64> buffer{};
};

namespace {

using Clock = std::chrono::steady_clock;

const KnownDevice* knownDeviceOf(libusb_device* device) {
    libusb_device_descriptor descriptor{};
    if (libusb_get_device_descriptor(device, &descriptor) != 0) return nullptr;
    return findKnownDevice(descriptor.idVendor, descriptor.idProduct);
}

// The first HID interface with an interrupt IN endpoint.
bool findInterruptEndpoint(libusb_device* device, int& interfaceNumber, std::uint8_t& endpoint) {
    libusb_config_descriptor* config = nullptr;
    if (libusb_get_active_config_descriptor(device, &config) != 0) return false;
    bool found = false;
    for (int i = 0; i < config->bNumInterfaces && !found; ++i) {
        const libusb_interface& interface = config->interface[i];
        for (int a = 0; a < interface.num_altsetting && !found; ++a) {
            const libusb_interface_descriptor& alt = interface.altsetting[a];
            if (alt.bInterfaceClass != LIBUSB_CLASS_HID) continue;
            for (int e = 0; e < alt.bNumEndpoints; ++e) {
                const libusb_endpoint_descriptor& ep = alt.endpoint[e];
                if ((ep.bmAttributes & LIBUSB_TRANSFER_TYPE_MASK) ==
                        LIBUSB_TRANSFER_TYPE_INTERRUPT &&
                    (ep.bEndpointAddress & LIBUSB_ENDPOINT_DIR_MASK) == LIBUSB_ENDPOINT_IN) {
                    interfaceNumber = alt.bInterfaceNumber;
                    endpoint = ep.bEndpointAddress;
                    found = true;
                    break;
                }
            }
        }
    }
    libusb_free_config_descriptor(config);
    return found;
}

}  // namespace

// Static callbacks need the private members; this friend gathers them.
struct SpaceMouseUsbAccess {
    static void LIBUSB_CALL onTransfer(libusb_transfer* transfer) {
        auto* usb = static_cast<SpaceMouseInput::Usb*>(transfer->user_data);
        SpaceMouseInput* owner = usb->owner;
        if (transfer->status == LIBUSB_TRANSFER_COMPLETED) {
            {
                std::lock_guard lock(owner->mMutex);
                applyReport({usb->buffer.data(), static_cast<std::size_t>(transfer->actual_length)},
                            owner->mState);
            }
            if (owner->mOnChange) owner->mOnChange();
            if (!owner->mStop && libusb_submit_transfer(transfer) == 0) return;
        } else if (transfer->status == LIBUSB_TRANSFER_TIMED_OUT && !owner->mStop) {
            if (libusb_submit_transfer(transfer) == 0) return;
        }
        usb->transferActive = false;
        if (transfer->status != LIBUSB_TRANSFER_CANCELLED) usb->deviceGone = true;
    }

    static int LIBUSB_CALL onHotplug(libusb_context*, libusb_device* device,
                                     libusb_hotplug_event event, void* userData) {
        auto* usb = static_cast<SpaceMouseInput::Usb*>(userData);
        if (event == LIBUSB_HOTPLUG_EVENT_DEVICE_ARRIVED && knownDeviceOf(device) != nullptr) {
            // Opening is not allowed inside the callback: queue it for run().
            usb->arrived.push_back(libusb_ref_device(device));
        } else if (event == LIBUSB_HOTPLUG_EVENT_DEVICE_LEFT && usb->handle != nullptr &&
                   libusb_get_device(usb->handle) == device) {
            usb->deviceGone = true;
        }
        return 0;
    }

    static bool open(SpaceMouseInput::Usb& usb, libusb_device* device) {
        const KnownDevice* known = knownDeviceOf(device);
        if (known == nullptr) return false;
        int interfaceNumber = -1;
        std::uint8_t endpoint = 0;
        if (!findInterruptEndpoint(device, interfaceNumber, endpoint)) return false;
        libusb_device_handle* handle = nullptr;
        if (int rc = libusb_open(device, &handle); rc != 0) {
            usb.owner->setStatus(std::string(known->name) + " found but not opened (" +
                                     libusb_strerror(static_cast<libusb_error>(rc)) +
                                     "; see deploy/udev/99-obscura-spacemouse.rules)",
                                 false);
            return false;
        }
        libusb_set_auto_detach_kernel_driver(handle, 1);
        if (int rc = libusb_claim_interface(handle, interfaceNumber); rc != 0) {
            usb.owner->setStatus(std::string(known->name) + " busy (" +
                                     libusb_strerror(static_cast<libusb_error>(rc)) + ")",
                                 false);
            libusb_close(handle);
            return false;
        }
        usb.handle = handle;
        usb.interfaceNumber = interfaceNumber;
        usb.deviceName = std::string(known->name);
        usb.deviceGone = false;
        usb.transfer = libusb_alloc_transfer(0);
        libusb_fill_interrupt_transfer(usb.transfer, handle, endpoint, usb.buffer.data(),
                                       static_cast<int>(usb.buffer.size()), &onTransfer, &usb, 0);
        usb.transferActive = libusb_submit_transfer(usb.transfer) == 0;
        if (!usb.transferActive) {
            close(usb);
            return false;
        }
        usb.owner->setStatus(usb.deviceName + " connected", true);
        std::fprintf(stderr, "obscura-client: %s connected\n", usb.deviceName.c_str());
        return true;
    }

    static void close(SpaceMouseInput::Usb& usb) {
        if (usb.transfer != nullptr) {
            if (usb.transferActive) {
                libusb_cancel_transfer(usb.transfer);
                // The cancellation completes through the event loop.
                const auto deadline = Clock::now() + std::chrono::seconds(1);
                while (usb.transferActive && Clock::now() < deadline) {
                    timeval tv{0, 50000};
                    libusb_handle_events_timeout_completed(usb.context, &tv, nullptr);
                }
            }
            if (!usb.transferActive) libusb_free_transfer(usb.transfer);
            usb.transfer = nullptr;
        }
        if (usb.handle != nullptr) {
            libusb_release_interface(usb.handle, usb.interfaceNumber);
            libusb_close(usb.handle);
            usb.handle = nullptr;
            std::fprintf(stderr, "obscura-client: %s disconnected\n", usb.deviceName.c_str());
        }
        {
            // A vanished device must not leave the camera spinning.
            std::lock_guard lock(usb.owner->mMutex);
            usb.owner->mState = {};
        }
        usb.owner->setStatus("no 3D mouse found", false);
        if (usb.owner->mOnChange) usb.owner->mOnChange();
    }

    static void rescan(SpaceMouseInput::Usb& usb) {
        libusb_device** list = nullptr;
        const ssize_t count = libusb_get_device_list(usb.context, &list);
        for (ssize_t i = 0; i < count && usb.handle == nullptr; ++i)
            if (knownDeviceOf(list[i]) != nullptr) open(usb, list[i]);
        if (count >= 0) libusb_free_device_list(list, 1);
    }
};

SpaceMouseInput::SpaceMouseInput(std::function<void()> onChange) : mOnChange(std::move(onChange)) {
    mThread = std::thread([this] { run(); });
}

SpaceMouseInput::~SpaceMouseInput() {
    mStop = true;
    if (mThread.joinable()) mThread.join();
}

SixDofState SpaceMouseInput::state() const {
    std::lock_guard lock(mMutex);
    return mState;
}

bool SpaceMouseInput::connected() const {
    std::lock_guard lock(mMutex);
    return mConnected;
}

std::string SpaceMouseInput::status() const {
    std::lock_guard lock(mMutex);
    return mStatus;
}

void SpaceMouseInput::setStatus(std::string status, bool connected) {
    std::lock_guard lock(mMutex);
    mStatus = std::move(status);
    mConnected = connected;
}

void SpaceMouseInput::run() {
    Usb usb;
    usb.owner = this;
    if (int rc = libusb_init(&usb.context); rc != 0) {
        setStatus(std::string("no USB access: ") + libusb_strerror(static_cast<libusb_error>(rc)),
                  false);
        return;
    }
    const bool hotplug = libusb_has_capability(LIBUSB_CAP_HAS_HOTPLUG) != 0;
    if (hotplug) {
        // ENUMERATE reports devices already plugged in as arrivals too.
        for (std::uint16_t vendor : {VENDOR_LOGITECH, VENDOR_3DCONNEXION}) {
            if (libusb_hotplug_register_callback(
                    usb.context,
                    static_cast<libusb_hotplug_event>(LIBUSB_HOTPLUG_EVENT_DEVICE_ARRIVED |
                                                      LIBUSB_HOTPLUG_EVENT_DEVICE_LEFT),
                    LIBUSB_HOTPLUG_ENUMERATE, vendor, LIBUSB_HOTPLUG_MATCH_ANY,
                    LIBUSB_HOTPLUG_MATCH_ANY, &SpaceMouseUsbAccess::onHotplug, &usb,
                    &usb.hotplug[static_cast<std::size_t>(usb.hotplugCount)]) == 0)
                ++usb.hotplugCount;
        }
    }
    auto nextScan = Clock::now();
    while (!mStop) {
        timeval tv{0, 100000};
        libusb_handle_events_timeout_completed(usb.context, &tv, nullptr);
        if (usb.deviceGone) SpaceMouseUsbAccess::close(usb);
        for (libusb_device* device : usb.arrived) {
            if (usb.handle == nullptr) SpaceMouseUsbAccess::open(usb, device);
            libusb_unref_device(device);
        }
        usb.arrived.clear();
        if (!hotplug && usb.handle == nullptr && Clock::now() >= nextScan) {
            SpaceMouseUsbAccess::rescan(usb);
            nextScan = Clock::now() + std::chrono::seconds(2);
        }
    }
    if (usb.handle != nullptr) SpaceMouseUsbAccess::close(usb);
    for (int i = 0; i < usb.hotplugCount; ++i)
        libusb_hotplug_deregister_callback(usb.context, usb.hotplug[static_cast<std::size_t>(i)]);
    for (libusb_device* device : usb.arrived) libusb_unref_device(device);
    libusb_exit(usb.context);
}

}  // namespace obscura::native
