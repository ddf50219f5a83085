# A selection record (scripts/selection.py): commit it before the test range is flown.
rule: 'the seed with the largest mean flight distance over the selection range''s
  200 family flights (the Overall table), fixed in results/depth_d435/README.md before
  seed 2''s selection flights: seed 1, 43.57 m (seed 2 40.55 m, seed 0 32.89 m)'
selection_report:
  path: benchmark_selection.md
  sha256: 88c2f120fc066bb189e5760ceaf50b0ff224af25854aaf01abfc24aa9443b95c
policies:
  improved_depth_seed1:
    file: policy.pt
    sha256: 404279a9aea6dbb18f02b019ac6faf700907b1f74b9dc0e93466ffe185bdfe17
written: '2026-12-24T05:31:18Z'
commit: cd127b6
