#pragma once
// RAII for DDS entities and QoS objects. The only place in the project that calls dds_delete.

#include "datethin/dds/error.hpp"

#include <dds/dds.h>

#include <string>
#include <utility>

namespace datethin::dds {

// Owns one entity handle; deleting it deletes its children too (Cyclone semantics), so owners
// must be destroyed after the entities they contain: declare children after parents.
class Entity {
 public:
  Entity() = default;
  explicit Entity(dds_entity_t handle) : handle_(handle) {}
  Entity(const Entity&) = delete;
  Entity& operator=(const Entity&) = delete;
  Entity(Entity&& other) noexcept : handle_(std::exchange(other.handle_, 0)) {}
  Entity& operator=(Entity&& other) noexcept {
    if (this != &other) {
      reset();
      handle_ = std::exchange(other.handle_, 0);
    }
    return *this;
  }
  ~Entity() { reset(); }

  [[nodiscard]] dds_entity_t handle() const { return handle_; }
  [[nodiscard]] explicit operator bool() const { return handle_ > 0; }
  void reset() {
    if (handle_ > 0) (void)dds_delete(handle_);  // a parent may already have deleted it
    handle_ = 0;
  }

 private:
  dds_entity_t handle_ = 0;
};

// Owns a dds_qos_t.
class Qos {
 public:
  Qos() : qos_(dds_create_qos()) {}
  Qos(const Qos& other) : qos_(dds_create_qos()) { (void)dds_copy_qos(qos_, other.qos_); }
  Qos& operator=(const Qos& other) {
    if (this != &other) (void)dds_copy_qos(qos_, other.qos_);
    return *this;
  }
  ~Qos() { dds_delete_qos(qos_); }
  [[nodiscard]] dds_qos_t* get() const { return qos_; }

 private:
  dds_qos_t* qos_;
};

class Participant {
 public:
  explicit Participant(dds_domainid_t domain_id);
  [[nodiscard]] dds_entity_t handle() const { return entity_.handle(); }
  [[nodiscard]] dds_domainid_t domain_id() const { return domain_id_; }

 private:
  Entity entity_;
  dds_domainid_t domain_id_;
};

}  // namespace datethin::dds
