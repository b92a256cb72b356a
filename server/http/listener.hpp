#pragma once

#include <boost/asio/ip/tcp.hpp>
#include <boost/asio/steady_timer.hpp>
#include <memory>

#include "server/http/app_context.hpp"

namespace leadtime::server {

// Accepts TCP connections and hands each to an HttpSession.
class Listener : public std::enable_shared_from_this<Listener> {
 public:
  // Binds and listens; throws leadtime::Error naming the address if it cannot.
  Listener(boost::asio::io_context& ioc, const boost::asio::ip::tcp::endpoint& endpoint, AppContext& app);

  void run();
  [[nodiscard]] boost::asio::ip::tcp::endpoint local_endpoint() const { return acceptor_.local_endpoint(); }

 private:
  void do_accept();
  void on_accept(const boost::system::error_code& ec, boost::asio::ip::tcp::socket socket);

  boost::asio::io_context& ioc_;
  boost::asio::ip::tcp::acceptor acceptor_;
  boost::asio::steady_timer retry_timer_;
  AppContext& app_;
};

}  // namespace leadtime::server
