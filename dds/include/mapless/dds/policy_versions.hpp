#pragma once
// Which policy update a training agent takes: the trainer numbers its weights by version within a
// session (a restarted trainer, resumed from its checkpoint, starts a new session). Plain C++.

#include <cstdint>

namespace mapless::dds {

/// The version of the actor in use and the trainer session it came from.
class PolicyVersions {
 public:
  enum class Verdict {
    kTake,        // a newer version of the same session, or the first update seen
    kNewSession,  // another trainer session: taken whatever its number, and the agent resyncs
    kRepeat,      // the version in use, sent again while the trainer waits: nothing to do
    kStale,       // an older version of the same session: refused
  };

  /// What to do with an update of `version` from trainer `session`; a taken one becomes current.
  Verdict offer(std::uint64_t session, std::uint32_t version) {
    const bool new_session = known_ && session != session_;
    if (!new_session && static_cast<long>(version) == version_) return Verdict::kRepeat;
    if (!new_session && static_cast<long>(version) < version_) return Verdict::kStale;
    version_ = static_cast<long>(version);
    session_ = session;
    known_ = true;
    return new_session ? Verdict::kNewSession : Verdict::kTake;
  }

  /// The version in use; -1 before the first update.
  long version() const { return version_; }

 private:
  long version_ = -1;
  std::uint64_t session_ = 0;
  bool known_ = false;
};

}  // namespace mapless::dds
