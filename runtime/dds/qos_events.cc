#include "runtime/dds/qos_events.h"

#include "runtime/dds/dds_env.h"

namespace ctab::dds {

namespace {

void OnRequestedIncompatible(dds_entity_t, const dds_requested_incompatible_qos_status_t status,
                             void* arg) {
  auto* e = static_cast<QosEventLog::Endpoint*>(arg);
  e->owner->Report(*e, /*our_reader=*/true, status.total_count, status.last_policy_id);
}

void OnOfferedIncompatible(dds_entity_t, const dds_offered_incompatible_qos_status_t status,
                           void* arg) {
  auto* e = static_cast<QosEventLog::Endpoint*>(arg);
  e->owner->Report(*e, /*our_reader=*/false, status.total_count, status.last_policy_id);
}

}  // namespace

std::string QosPolicyName(uint32_t id) {
  switch (id) {
    case DDS_USERDATA_QOS_POLICY_ID: return "USER_DATA";
    case DDS_DURABILITY_QOS_POLICY_ID: return "DURABILITY";
    case DDS_PRESENTATION_QOS_POLICY_ID: return "PRESENTATION";
    case DDS_DEADLINE_QOS_POLICY_ID: return "DEADLINE";
    case DDS_LATENCYBUDGET_QOS_POLICY_ID: return "LATENCY_BUDGET";
    case DDS_OWNERSHIP_QOS_POLICY_ID: return "OWNERSHIP";
    case DDS_OWNERSHIPSTRENGTH_QOS_POLICY_ID: return "OWNERSHIP_STRENGTH";
    case DDS_LIVELINESS_QOS_POLICY_ID: return "LIVELINESS";
    case DDS_TIMEBASEDFILTER_QOS_POLICY_ID: return "TIME_BASED_FILTER";
    case DDS_PARTITION_QOS_POLICY_ID: return "PARTITION";
    case DDS_RELIABILITY_QOS_POLICY_ID: return "RELIABILITY";
    case DDS_DESTINATIONORDER_QOS_POLICY_ID: return "DESTINATION_ORDER";
    case DDS_HISTORY_QOS_POLICY_ID: return "HISTORY";
    case DDS_RESOURCELIMITS_QOS_POLICY_ID: return "RESOURCE_LIMITS";
    case DDS_ENTITYFACTORY_QOS_POLICY_ID: return "ENTITY_FACTORY";
    case DDS_WRITERDATALIFECYCLE_QOS_POLICY_ID: return "WRITER_DATA_LIFECYCLE";
    case DDS_READERDATALIFECYCLE_QOS_POLICY_ID: return "READER_DATA_LIFECYCLE";
    case DDS_TOPICDATA_QOS_POLICY_ID: return "TOPIC_DATA";
    case DDS_GROUPDATA_QOS_POLICY_ID: return "GROUP_DATA";
    case DDS_TRANSPORTPRIORITY_QOS_POLICY_ID: return "TRANSPORT_PRIORITY";
    case DDS_LIFESPAN_QOS_POLICY_ID: return "LIFESPAN";
    case DDS_DURABILITYSERVICE_QOS_POLICY_ID: return "DURABILITY_SERVICE";
    case DDS_PROPERTY_QOS_POLICY_ID: return "PROPERTY";
    case DDS_TYPE_CONSISTENCY_ENFORCEMENT_QOS_POLICY_ID: return "TYPE_CONSISTENCY_ENFORCEMENT";
    case DDS_DATA_REPRESENTATION_QOS_POLICY_ID: return "DATA_REPRESENTATION";
    default: return "policy " + std::to_string(id);
  }
}

QosEventLog::QosEventLog(LogFn log) : log_(std::move(log)) {}

QosEventLog::~QosEventLog() {
  for (dds_listener_t* l : listeners_) dds_delete_listener(l);
}

const dds_listener_t* QosEventLog::ForReader(const std::string& topic) {
  auto e = std::make_unique<Endpoint>();
  e->owner = this;
  e->topic = topic;
  dds_listener_t* l = dds_create_listener(e.get());
  dds_lset_requested_incompatible_qos(l, OnRequestedIncompatible);
  endpoints_.push_back(std::move(e));
  listeners_.push_back(l);
  return l;
}

const dds_listener_t* QosEventLog::ForWriter(const std::string& topic) {
  auto e = std::make_unique<Endpoint>();
  e->owner = this;
  e->topic = topic;
  dds_listener_t* l = dds_create_listener(e.get());
  dds_lset_offered_incompatible_qos(l, OnOfferedIncompatible);
  endpoints_.push_back(std::move(e));
  listeners_.push_back(l);
  return l;
}

void QosEventLog::Report(Endpoint& e, bool our_reader, uint32_t total, uint32_t policy_id) {
  const int64_t now = MonotonicNs();
  int64_t last = e.last_log_ns.load(std::memory_order_relaxed);
  if (last != 0 && now - last < 1000000000) return;
  if (!e.last_log_ns.compare_exchange_strong(last, now, std::memory_order_relaxed)) return;
  const std::string policy = QosPolicyName(policy_id);
  log_("incompatible QoS on " + e.topic + ": a remote " + (our_reader ? "writer" : "reader") +
       " is not matched with our " + (our_reader ? "reader" : "writer") + ", policy " + policy +
       " (" + std::to_string(total) + " so far; docs/dds-protocol.md section 4)");
}

}  // namespace ctab::dds
