#pragma once
/// \file
/// WithdrawalPort: the fleet authority's withdrawals over auvmap/withdrawals
/// (security on). A list that arrives is honoured only when its signature
/// is the authority's (the security directory's ca.pem) and its revision
/// is newer than the one held: the verifier then refuses the withdrawn
/// keys' later measurements from the next one it checks, the participant
/// drops whatever the withdrawn identities' participants write from then
/// on, the owner removes the measurements it holds (Take), and the list
/// and its revocation list are saved
/// into the security directory, where a restarted participant finds them
/// (its handshakes then refuse the withdrawn identities too). Publish is
/// the operator's console's (the field server's live view).
///
/// Thread safety: none; the owner's loop.

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "auvmap/common/signing.hpp"
#include "auvmap/common/withdrawals.hpp"
#include "auvmap/dds/participant.hpp"

namespace auvmap::dds {

class WithdrawalPort {
 public:
  /// \pre the participant and the verifier outlive the port. The list the
  /// verifier read at start (if any) is the first that Take returns.
  WithdrawalPort(Participant& participant, std::string security_dir, MeasurementVerifier& verifier);

  /// The lists newly honoured since the last call, oldest first; a list
  /// that is not the authority's, not well formed or not newer is named
  /// in `rejects`.
  std::vector<WithdrawalList> Take(std::vector<std::string>& rejects);

  /// Checks and honours the files (`auvmap withdraw`'s withdrawn.p7s and
  /// crl.pem) and publishes them to the fleet. Returns the list (and a note
  /// when it could not be saved), or why not (the rule) and no list; the
  /// caller hands the list to its core (Take does not return it).
  struct Offer {
    std::optional<WithdrawalList> list;
    std::string error;
  };
  Offer Publish(const std::string& signed_list, const std::string& crl);

 private:
  /// Verifies, parses and honours; saves the files (`unsaved`: why not).
  /// \throws InputError when it is not to be honoured.
  struct Honoured {
    WithdrawalList list;
    std::string unsaved;
  };
  Honoured Honour(const std::string& signed_list, const std::string& crl);
  /// From now on, nothing the listed identities' participants write is
  /// taken (Participant::Withdraw).
  void CutOff(const WithdrawalList& list);

  std::string dir_;
  MeasurementVerifier& verifier_;
  Reader<::auvmap::Withdrawals> reader_;
  std::optional<Writer<::auvmap::Withdrawals>> writer_;
  Participant& participant_;
  std::vector<WithdrawalList> pending_;
};

}  // namespace auvmap::dds
