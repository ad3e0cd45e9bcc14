# a materials library with a mistake (used by 46_error_in_included_file.yaml)
materials:
  steel:
    type: elastic
    density: "7.85 g/cm^3"
    E: "210 GPa"
    nu: "0.3 mm"
