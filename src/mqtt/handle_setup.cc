// The libmosquitto handle of a client: created with every option of Options, its callbacks
// pointed at MqttClient::Impl.
#include <mqtt_protocol.h>

#include <cerrno>

#include "client_impl.h"
#include "library.h"

namespace catenary::mqtt {

namespace {

std::uint64_t fnv1a(const std::string& s) {
  std::uint64_t h = 0xcbf29ce484222325ull;
  for (unsigned char c : s) h = (h ^ c) * 0x100000001b3ull;
  return h;
}

BackoffOptions seeded(BackoffOptions b, const std::string& client_id) {
  // Two daemons with the same configuration but other ids do not retry in step.
  if (b.seed == 0) b.seed = fnv1a(client_id);
  return b;
}

MqttClient::Impl* impl_of(void* obj) { return static_cast<MqttClient::Impl*>(obj); }

}  // namespace

MqttClient::Impl::Impl(Options o, Handlers h, std::shared_ptr<spdlog::logger> l)
    : opts(std::move(o)),
      handlers(std::move(h)),
      logger(l ? std::move(l) : spdlog::default_logger()),
      conn(seeded(opts.backoff, opts.client_id), std::chrono::seconds(opts.connect_timeout_s),
           std::chrono::duration_cast<Clock::duration>(
               std::chrono::duration<double>(opts.stable_connection_s)),
           Clock::now()) {}

bool MqttClient::Impl::setup_handle(std::string* error) {
  using detail::errno_text;
  using detail::mosq_error_text;
  auto fail = [&](const std::string& what) {
    if (error) *error = what;
    return false;
  };
  detail::ensure_library();
  endpoint = opts.host + ":" + std::to_string(opts.port);
  host_is_numeric = detail::numeric_address(opts.host).has_value();

  // clean_session is Clean Start under MQTT 5: false resumes the session if any.
  m = mosquitto_new(opts.client_id.c_str(), opts.clean_start, this);
  if (m == nullptr) return fail("mosquitto_new failed: " + errno_text(errno));
  mosquitto_int_option(m, MOSQ_OPT_PROTOCOL_VERSION, MQTT_PROTOCOL_V5);
  // Other threads publish while the network thread runs the loop.
  mosquitto_threaded_set(m, true);
  int rc = mosquitto_int_option(m, MOSQ_OPT_SEND_MAXIMUM, opts.max_inflight);
  if (rc != MOSQ_ERR_SUCCESS) return fail("max_inflight: " + mosq_error_text(rc, errno));
  if (!opts.username.empty()) {
    rc = mosquitto_username_pw_set(m, opts.username.c_str(),
                                   opts.password.empty() ? nullptr : opts.password.c_str());
    if (rc != MOSQ_ERR_SUCCESS) return fail("username: " + mosq_error_text(rc, errno));
  }
  if (opts.tls.enabled) {
    auto opt = [](const std::string& s) { return s.empty() ? nullptr : s.c_str(); };
    rc = mosquitto_tls_set(m, opt(opts.tls.ca_file), opt(opts.tls.ca_dir), opt(opts.tls.cert_file),
                           opt(opts.tls.key_file), nullptr);
    if (rc != MOSQ_ERR_SUCCESS)
      return fail("tls: the library refused the CA/certificate/key files: " +
                  mosq_error_text(rc, errno));
    if (opts.tls.insecure_skip_verify) {
      // SSL_VERIFY_NONE (0) and no host name check: the only way verification goes off.
      mosquitto_tls_opts_set(m, 0, nullptr, nullptr);
      mosquitto_tls_insecure_set(m, true);
      logger->warn("MQTT {}: TLS certificate verification is DISABLED "
                   "(tls.insecure_skip_verify); the connection can be intercepted",
                   endpoint);
    }
  }
  if (opts.will && !set_will(*opts.will, error)) return false;
  if (!store_connect_properties(error)) return false;
  register_callbacks();
  return true;
}

// Registers `w` as the will of the next CONNECT (the library sends the one set last).
bool MqttClient::Impl::set_will(const Will& w, std::string* error) {
  mosquitto_property* will_props = nullptr;
  if (w.delay_s > 0) mosquitto_property_add_int32(&will_props, MQTT_PROP_WILL_DELAY_INTERVAL, w.delay_s);
  const int rc = mosquitto_will_set_v5(m, w.topic.c_str(), static_cast<int>(w.payload.size()), w.payload.data(),
                                       w.qos, w.retain, will_props);
  if (rc != MOSQ_ERR_SUCCESS) {
    mosquitto_property_free_all(&will_props);
    if (error) *error = "will: " + detail::mosq_error_text(rc, errno);
    return false;
  }
  will = w;
  return true;
}

// mosquitto_connect_bind_v5 is the only call that takes CONNECT properties, and it blocks in
// the TCP connect (minutes to a silent host). It stores the properties before it checks its
// other arguments, and the asynchronous connects that follow send the stored ones (lib/
// connect.c, the same from 2.0.11 to 2.0.18). Called with a keepalive below the library's
// minimum of 5 it stores them and returns MOSQ_ERR_INVAL at once, touching no socket; every
// attempt is then a non-blocking mosquitto_connect_bind_async. Should a library version stop
// doing so, the persistent-session and maximum-packet-size tests fail.
bool MqttClient::Impl::store_connect_properties(std::string* error) {
  constexpr int kInvalidKeepalive = 1;
  mosquitto_property* props = nullptr;
  if (opts.session_expiry_s > 0)
    mosquitto_property_add_int32(&props, MQTT_PROP_SESSION_EXPIRY_INTERVAL, opts.session_expiry_s);
  // The broker sends no packet larger than this (it drops such a PUBLISH and logs it).
  mosquitto_property_add_int32(&props, MQTT_PROP_MAXIMUM_PACKET_SIZE,
                               static_cast<std::uint32_t>(opts.max_packet_bytes()));
  const int rc = mosquitto_connect_bind_v5(m, opts.host.c_str(), opts.port, kInvalidKeepalive,
                                           nullptr, props);
  mosquitto_property_free_all(&props);
  if (rc == MOSQ_ERR_INVAL) return true;
  if (error)
    *error = "the library did not take the CONNECT properties (session_expiry_s, "
             "max_payload_bytes): " + detail::mosq_error_text(rc, errno);
  return false;
}

void MqttClient::Impl::register_callbacks() {
  mosquitto_connect_v5_callback_set(
      m, [](mosquitto*, void* obj, int rc, int flags, const mosquitto_property*) {
        impl_of(obj)->on_connect(rc, flags);
      });
  mosquitto_disconnect_v5_callback_set(
      m, [](mosquitto*, void* obj, int rc, const mosquitto_property*) {
        impl_of(obj)->on_disconnect(rc);
      });
  mosquitto_publish_v5_callback_set(
      m, [](mosquitto*, void* obj, int mid, int reason, const mosquitto_property*) {
        impl_of(obj)->on_publish(mid, reason);
      });
  mosquitto_message_v5_callback_set(
      m, [](mosquitto*, void* obj, const mosquitto_message* msg, const mosquitto_property*) {
        impl_of(obj)->on_message(*msg);
      });
  mosquitto_subscribe_v5_callback_set(
      m, [](mosquitto*, void* obj, int mid, int count, const int* reasons, const mosquitto_property*) {
        impl_of(obj)->on_subscribe(mid, count, reasons);
      });
  set_library_log(true);
}

void MqttClient::Impl::set_library_log(bool on) {
  if (on == library_log_on) return;
  library_log_on = on;
  if (!on) {
    mosquitto_log_callback_set(m, nullptr);
    return;
  }
  mosquitto_log_callback_set(m, [](mosquitto*, void* obj, int level, const char* text) {
    impl_of(obj)->on_log(level, text);
  });
}

}  // namespace catenary::mqtt
