# Availability rate terms of one cylinder over a block [J/degCA]. Published by the analyser.
BlockHeader header              # block identity: index, crank window, sim time
uint8 cylinder                  # cylinder number 1..6
float64[] crank_angle_deg       # cylinder angle phi [degCA]
AvailabilityTerms main          # main chamber terms
AvailabilityTerms pre           # prechamber terms
AvailabilityTerms cylinder_total  # whole-cylinder terms (main + prechamber; throat terms cancel)
