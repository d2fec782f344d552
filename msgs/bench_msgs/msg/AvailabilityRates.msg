# Availability rate terms of one cylinder over a block [J/degCA]. Published by the analyser. The whole cylinder
# is main + pre term by term (the throat terms cancel; work, intake and exhaust are the main chamber's).
BlockHeader header              # block identity: index, crank window, sim time
uint8 cylinder                  # cylinder number 1..6
float64[] crank_angle_deg       # cylinder angle phi [degCA]
AvailabilityTerms main          # main chamber terms
AvailabilityTerms pre           # prechamber terms (no work, intake, exhaust or throat arrays: see AvailabilityTerms)
