"""tools/bench_live.py on a short coast: the events it times come in their order (the
server advertises before the contact model's first step, whose first message follows it),
and its client received the MCAP's messages."""

from __future__ import annotations

from tool_modules import load_tool

bench = load_tool("bench_live")


def test_a_short_live_run_is_timed_in_order() -> None:
    result = bench.bench_live(["coast", "--duration", "0.2", "--timestep", "0.002", "--forms",
                               "corrected", "--live-speed", "20"], duration=0.2, timeout=600)
    assert result.exit_status == 0
    assert result.channels > 0  # advertised before the first step
    assert result.main_s <= result.advertise_s < result.first_step_s
    assert result.first_step_s < result.first_contact_message_s
    assert result.same_as_mcap
