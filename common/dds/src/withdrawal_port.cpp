#include "auvmap/dds/withdrawal_port.hpp"

#include "auvmap/common/atomic_file.hpp"
#include "auvmap/common/demand.hpp"
#include "auvmap/common/security_files.hpp"

namespace auvmap::dds {

WithdrawalPort::WithdrawalPort(Participant& participant, std::string security_dir, MeasurementVerifier& verifier)
    : dir_(std::move(security_dir)),
      verifier_(verifier),
      reader_(participant.MakeReader<::auvmap::Withdrawals>()),
      participant_(participant) {
  if (verifier_.withdrawals().revision > 0) {
    CutOff(verifier_.withdrawals());
    pending_.push_back(verifier_.withdrawals());
  }
}

void WithdrawalPort::CutOff(const WithdrawalList& list) {
  std::vector<std::string> subjects;
  for (const Withdrawal& w : list.entries) subjects.push_back(w.subject);
  participant_.Withdraw(subjects);
}

WithdrawalPort::Honoured WithdrawalPort::Honour(const std::string& signed_list, const std::string& crl) {
  const std::string where = "withdrawals";
  WithdrawalList list = ParseWithdrawals(VerifiedContent(signed_list, dir_ + "/" + security::kCaFile, where), where);
  if (list.revision <= verifier_.withdrawals().revision)
    throw InputError(where + ": revision " + std::to_string(list.revision) + ": not newer than the one held (" +
                     std::to_string(verifier_.withdrawals().revision) + ")");
  if (crl.find("-----BEGIN X509 CRL-----") == std::string::npos)
    throw InputError(where + ".crl: must be a PEM certificate revocation list (auvmap withdraw's crl.pem)");
  verifier_.Withdraw(list);
  CutOff(list);
  // Where a restart finds them; a read-only security directory keeps the
  // list in force until the process ends.
  Honoured h{list, ""};
  std::string why;
  if (!WriteFileAtomically(dir_ + "/" + security::kWithdrawnFile, signed_list, &why) ||
      !WriteFileAtomically(dir_ + "/" + security::kRevocationFile, crl, &why))
    h.unsaved = "withdrawals revision " + std::to_string(list.revision) + ": honoured, but not saved for a restart: " + why;
  return h;
}

std::vector<WithdrawalList> WithdrawalPort::Take(std::vector<std::string>& rejects) {
  std::vector<::auvmap::Withdrawals> in;
  reader_.TakeAll(in);
  for (const auto& w : in) {
    if (w.revision() <= verifier_.withdrawals().revision) continue;  // held already (ours, or again)
    try {
      Honoured h = Honour(std::string(w.signed_list().begin(), w.signed_list().end()),
                          std::string(w.crl().begin(), w.crl().end()));
      if (!h.unsaved.empty()) rejects.push_back(h.unsaved);
      pending_.push_back(std::move(h.list));
    } catch (const InputError& e) {
      rejects.push_back(e.what());
    }
  }
  std::vector<WithdrawalList> out;
  out.swap(pending_);
  return out;
}

WithdrawalPort::Offer WithdrawalPort::Publish(const std::string& signed_list, const std::string& crl) {
  Offer o;
  try {
    Honoured h = Honour(signed_list, crl);
    o.list = h.list;
    o.error = h.unsaved;
  } catch (const InputError& e) {
    o.error = e.what();
    return o;
  }
  if (!writer_) writer_.emplace(participant_.MakeWriter<::auvmap::Withdrawals>());
  ::auvmap::Withdrawals msg;
  msg.revision(o.list->revision);
  msg.signed_list(std::vector<std::uint8_t>(signed_list.begin(), signed_list.end()));
  msg.crl(std::vector<std::uint8_t>(crl.begin(), crl.end()));
  writer_->Write(msg);
  return o;
}

}  // namespace auvmap::dds
