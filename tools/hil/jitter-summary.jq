# compare_cyclictest.sh's summary.json -> the HIL summary's cyclictest / loop keys (idle scenario,
# wake-up latency in us) and the whole comparison under jitter. Used by steps/jitter.sh and run.sh.
{summary: {
   cyclictest: (.idle.cyclictest | {p50, p99, max, count}),
   loop: ((.idle.ours | {p50, p99, max, count}) + {deadline_misses: .idle.deadline_misses}),
   jitter: {reduced: true, scenarios: .}}}
