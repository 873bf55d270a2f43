#!/usr/bin/python3
"""Tests of tools/fuzz-bus's account: every datagram sent is counted for its reason or was
dropped by the kernel on the receiving process's sockets (docs/RELIABILITY.md, "The account")."""

import importlib.machinery
import importlib.util
import os
import tempfile
import unittest

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
loader = importlib.machinery.SourceFileLoader("fuzz_bus", os.path.join(ROOT, "tools", "fuzz-bus"))
spec = importlib.util.spec_from_loader("fuzz_bus", loader)
fb = importlib.util.module_from_spec(spec)
loader.exec_module(fb)

UDP = """pid controller 111
pid controller 112
pid sequencer 211
  sl  local_address rem_address   st tx_queue rx_queue tr tm->when retrnsmt   uid  timeout inode ref pointer drops
  12: 00000000:1DF3 00000000:0000 07 00000000:00000000 00:00000000 00000000     0        0 111 2 0000000000000000 40
  13: 00000000:D431 00000000:0000 07 00000000:00000000 00:00000000 00000000     0        0 112 2 0000000000000000 2
  14: 00000000:1DF3 00000000:0000 07 00000000:00000000 00:00000000 00000000     0        0 211 2 0000000000000000 0
  15: 00000000:1DF3 00000000:0000 07 00000000:00000000 00:00000000 00000000     0        0 999 2 0000000000000000 77
"""


def gen_for(channel, sent_by_reason, stamp_rule=0):
    g = {"sent": sum(sent_by_reason.values()) + stamp_rule, "rejected_by_reason": sent_by_reason,
         "stamp_rule": stamp_rule, "real_before": 0, "real_during": 0, "real_after": 0,
         "withheld": 0}
    return {"channels": {channel: g}}


class Account(unittest.TestCase):
    def test_kernel_drops_summed_per_process_and_foreign_sockets_ignored(self):
        d = tempfile.mkdtemp()
        with open(os.path.join(d, "udp_drops.txt"), "w") as f:
            f.write(UDP)
        self.assertEqual(fb.kernel_drops(d), {"ubf_controller": 42, "dbhg_sequencer": 0})

    def row(self, counted):
        return {"drops_at_exit": {"dbhg_sequencer": {"DBHG_OP": counted}}}

    def test_exact_account(self):
        gen = gen_for("DBHG_OP", {"bad count": 10, "NaN": 5})
        table, per, ok = fb.account(self.row({"bad count": 10, "NaN": 5}), gen, {})
        self.assertTrue(ok)
        self.assertTrue([e for e in table if e["channel"] == "DBHG_OP"][0]["accounted"])

    def test_shortfall_explained_only_by_kernel_drops(self):
        gen = gen_for("DBHG_OP", {"bad count": 10, "NaN": 5})
        # 3 of "bad count" and every "NaN" never reached the process
        counted = {"bad count": 7}
        _, per, ok = fb.account(self.row(counted), gen, {"dbhg_sequencer": 8})
        self.assertTrue(ok)
        self.assertEqual(per["dbhg_sequencer"]["never_counted"], 8)
        _, per, ok = fb.account(self.row(counted), gen, {"dbhg_sequencer": 7})
        self.assertFalse(ok)
        self.assertFalse(per["dbhg_sequencer"]["explained_by_kernel_drops"])
        _, _, ok = fb.account(self.row(counted), gen, {})  # no kernel figure: not explained
        self.assertFalse(ok)

    def test_counting_more_than_was_sent_fails_whatever_the_kernel_dropped(self):
        gen = gen_for("DBHG_OP", {"bad count": 10})
        _, _, ok = fb.account(self.row({"bad count": 11}), gen, {"dbhg_sequencer": 100})
        self.assertFalse(ok)


if __name__ == "__main__":
    unittest.main()
