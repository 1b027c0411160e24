#include "obscura/net/WebSocketConnection.h"

#include "obscura/net/WebSocketConnectionImpl.h"

namespace obscura {

// The server's connections: TCP or TLS.
template class WebSocketConnection<AnyStream>;

}  // namespace obscura
