# included by ../library.yaml (paths here are relative to this folder)
curves:
  table: {csv: ../curve.csv, scale: 2}
