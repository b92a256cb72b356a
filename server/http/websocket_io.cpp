#include "server/http/websocket_io.hpp"

#include <boost/beast/websocket.hpp>

namespace leadtime::server::websocket_io {

void async_accept(Stream& ws, std::shared_ptr<const Request> upgrade, Completion done) {
  const Request& request = *upgrade;
  ws.async_accept(request, [upgrade = std::move(upgrade), done = std::move(done)](const boost::system::error_code& ec) {
    done(ec);
  });
}

void async_read(Stream& ws, boost::beast::flat_buffer& buffer, Completion done) {
  ws.async_read(buffer, std::move(done));
}

void async_write(Stream& ws, boost::asio::const_buffer message, Completion done) {
  ws.async_write(message, std::move(done));
}

void async_close(Stream& ws, const boost::beast::websocket::close_reason& reason, Completion done) {
  ws.async_close(reason, std::move(done));
}

}  // namespace leadtime::server::websocket_io
