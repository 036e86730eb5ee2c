"""twm-emu tools: recorder, replay, Rerun conversion, scenarios and the `twm` CLI."""
