#include "runtime/dds/reply_router.h"

#include <algorithm>
#include <cstring>
#include <string>

#include "runtime/dds/dds_env.h"

namespace ctab::dds {

ReplyRouter::ReplyRouter(dds_entity_t participant, dds_entity_t reply_topic,
                         dds_entity_t broadcast, const ReplyRouterOptions& options)
    : participant_(participant), topic_(reply_topic), broadcast_(broadcast), options_(options) {
  options_.max_creations_per_s = std::max(options_.max_creations_per_s, 1);
  routes_.reserve(std::min<size_t>(options_.max_routed, 4096) + 1);
  if (options_.max_routed > 0) creator_ = std::thread([this] { CreateLoop(); });
}

ReplyRouter::~ReplyRouter() {
  if (creator_.joinable()) {
    {
      std::lock_guard<std::mutex> lock(mu_);
      stop_ = true;
    }
    wake_.notify_one();
    creator_.join();
  }
  Collect();  // writers made after their client was released: to delete
  // What the thread left undone: publishers to delete (writers asked for
  // and not made are not made now).
  for (const Request& q : requests_) {
    if (q.kind == Request::kDelete) {
      dds_delete(q.entity);
      deleted_.fetch_add(1, std::memory_order_relaxed);
    }
  }
  for (auto& [id, r] : routes_) {
    if (r.publisher > 0) {
      dds_delete(r.publisher);
      deleted_.fetch_add(1, std::memory_order_relaxed);
      routed_.fetch_sub(1, std::memory_order_relaxed);
    }
  }
}

void ReplyRouter::CreateLoop() {
  std::unique_lock<std::mutex> lock(mu_);
  for (;;) {
    wake_.wait(lock, [this] { return stop_ || !requests_.empty(); });
    if (stop_) return;
    const Request q = requests_.front();
    requests_.pop_front();
    lock.unlock();
    switch (q.kind) {
      case Request::kCreate:
        Create(q.client_id);
        break;
      case Request::kAckWait: {
        // Everything the writer has written by now, acknowledged within
        // the wait: later writes do not move the point waited for.
        const bool ok = dds_wait_for_acks(q.entity, options_.ack_wait_ns) == DDS_RETCODE_OK;
        std::lock_guard<std::mutex> done(mu_);
        acked_.push_back({q.client_id, q.entity, q.match, ok});
        has_results_.store(true, std::memory_order_release);
        break;
      }
      case Request::kDelete:
        dds_delete(q.entity);
        deleted_.fetch_add(1, std::memory_order_relaxed);
        break;
    }
    lock.lock();
  }
}

void ReplyRouter::Create(uint64_t client_id) {
  Made m{client_id, 0, 0};
  const int64_t t0 = MonotonicNs();
  const std::string partition = RoutedReplyPartition(client_id);
  const char* names[1] = {partition.c_str()};
  dds_qos_t* pq = dds_create_qos();
  dds_qset_partition(pq, 1, names);
  const dds_entity_t pub = dds_create_publisher(participant_, pq, nullptr);
  dds_delete_qos(pq);
  if (pub > 0) {
    dds_qos_t* q = ReplyQos();
    const dds_entity_t w = dds_create_writer(pub, topic_, q, nullptr);
    dds_delete_qos(q);
    if (w > 0) {
      m.publisher = pub;
      m.writer = w;
    } else {
      dds_delete(pub);
    }
  }
  if (m.writer > 0) {
    const int64_t took = MonotonicNs() - t0;
    if (took > longest_create_ns_.load(std::memory_order_relaxed)) {
      longest_create_ns_.store(took, std::memory_order_relaxed);
    }
    created_.fetch_add(1, std::memory_order_relaxed);
  } else {
    create_failures_.fetch_add(1, std::memory_order_relaxed);
  }
  std::lock_guard<std::mutex> lock(mu_);
  made_.push_back(m);
  has_results_.store(true, std::memory_order_release);
}

void ReplyRouter::Ask(const Request& request) {
  {
    std::lock_guard<std::mutex> lock(mu_);
    requests_.push_back(request);  // bounded: one per route, and creations by their rate
  }
  wake_.notify_one();
}

void ReplyRouter::Collect() {
  if (!has_results_.load(std::memory_order_acquire)) return;
  std::vector<Made> made;
  std::vector<Acked> acked;
  {
    std::lock_guard<std::mutex> lock(mu_);
    made.swap(made_);
    acked.swap(acked_);
    has_results_.store(false, std::memory_order_relaxed);
  }
  for (const Made& m : made) {
    auto it = routes_.find(m.client_id);
    if (it != routes_.end() && it->second.pending) {
      // A failed creation (e.g. access control refusing the partition) is
      // not asked for again until the client is released: the entry
      // stays, writer 0, and the client is served by broadcast.
      it->second.pending = false;
      it->second.publisher = m.publisher;
      it->second.writer = m.writer;
      if (m.publisher > 0) routed_.fetch_add(1, std::memory_order_relaxed);
    } else if (m.publisher > 0) {
      // Released while it was being made (or made twice: released and
      // back): not needed.
      Ask({Request::kDelete, m.client_id, m.publisher, 0});
    }
  }
  for (const Acked& a : acked) {
    auto it = routes_.find(a.client_id);
    if (it == routes_.end() || it->second.writer != a.writer) continue;  // released since
    Route& r = it->second;
    r.asking = false;
    // An answer about an earlier match (the reader left meanwhile) says
    // nothing about this one: asked again.
    if (a.ok && a.match == r.match && r.matched_ns >= 0) {
      r.acked = true;
      switched_.fetch_add(1, std::memory_order_relaxed);
    } else if (!a.ok) {
      r.ask_after_ns = MonotonicNs() + options_.ack_retry_ns;
    }
  }
}

void ReplyRouter::Delete(Route& r) {
  if (r.publisher > 0) {
    Ask({Request::kDelete, 0, r.publisher, 0});
    routed_.fetch_sub(1, std::memory_order_relaxed);
  }
  r = Route{};
}

ReplyRouter::Route* ReplyRouter::RouteOf(uint64_t client_id, int64_t now_ns) {
  auto it = routes_.find(client_id);
  if (it != routes_.end()) return &it->second;
  if (routes_.size() >= options_.max_routed) return nullptr;
  if (now_ns - window_start_ns_ >= 1'000'000'000) {
    window_start_ns_ = now_ns;
    window_creations_ = 0;
  }
  if (window_creations_ >= options_.max_creations_per_s) return nullptr;
  ++window_creations_;
  Route& r = routes_[client_id];
  r.pending = true;
  Ask({Request::kCreate, client_id, 0, 0});
  return &r;
}

dds_return_t ReplyRouter::Write(const ctab_dds_Reply& reply, int64_t now_ns) {
  Collect();
  Route* r = options_.max_routed > 0 ? RouteOf(reply.client_id, now_ns) : nullptr;
  bool routed = false, broadcast = true;
  if (r != nullptr && r->writer > 0) {
    dds_publication_matched_status_t m;
    if (dds_get_publication_matched_status(r->writer, &m) == 0 && m.current_count > 0) {
      if (r->matched_ns < 0) {
        r->matched_ns = now_ns;
        ++r->match;
      }
      routed = true;
      // Routed only once the overlap has passed and the reader has
      // acknowledged what the routed writer had written by then (so it
      // has discovered the writer: under load that can take longer than
      // the overlap), waited for on the router thread. Meanwhile the
      // routed writer is left idle (broadcast only): Cyclone asks its
      // readers for an acknowledgement only once a writer has not written
      // for a heartbeat interval, never while it writes every
      // millisecond. A reader that does not acknowledge in time gets both
      // again, and is asked again later.
      if (!r->acked) {
        if (!r->asking && now_ns - r->matched_ns >= options_.overlap_ns &&
            now_ns >= r->ask_after_ns) {
          r->asking = true;
          Ask({Request::kAckWait, reply.client_id, r->writer, r->match});
        }
        if (r->asking) routed = false;
      }
      broadcast = !r->acked;
    } else {
      r->matched_ns = -1;  // no reader (yet, or any more): broadcast
      r->acked = false;
    }
  }
  const dds_return_t rc = routed ? dds_write(r->writer, &reply) : 0;
  if (!broadcast) return rc;
  const dds_return_t b = dds_write(broadcast_, &reply);
  // In the overlap one write that succeeded delivers the reply.
  return routed && rc == 0 ? 0 : b;
}

void ReplyRouter::Release(uint64_t client_id) {
  auto it = routes_.find(client_id);
  if (it != routes_.end()) {
    Delete(it->second);
    routes_.erase(it);
  }
  ctab_dds_Reply key;
  std::memset(&key, 0, sizeof key);
  key.client_id = client_id;
  // Unregister (and, with the default writer QoS, dispose): the writer
  // drops the instance and what it retains of it.
  dds_unregister_instance(broadcast_, &key);
}

}  // namespace ctab::dds
