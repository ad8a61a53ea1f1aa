animal_id: D
species: Carausius morosus
leg: right middle
muscle: extensor tibiae
date: '2009-06-14'
experimenter: virtual lab
rest_length_mm: 1.41
source:
  kind: synthetic
  generator: insectmodel.virtual_lab
  version: 1.4.0
  seed: 104
notes: Synthetic recording of the thesis's session (section 3.2.4) made by the virtual
  lab; with sensor noise and drift.
