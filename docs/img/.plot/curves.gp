set terminal pngcairo noenhanced size 1400,1000 font ',10'
set output '/work/main/docs/img/tradeoffs_curves.png'
set datafile separator ','
set multiplot layout 2,1
set grid
set key outside right top
set xlabel 'axial strain [%]'
set ylabel 'tensile stress 2P/(pi D t) [kPa]'
set xrange [0:4.5]
set yrange [0:*]
set title 'resolution (0.01 m/s)'
plot '/work/main/out/tradeoffs/res12/stress_strain.csv' using (100*column('axial_strain')):(column('tensile_stress_Pa')/1e3) with lines lw 1.5 title 'res12: N=12, 0.01 m/s', '/work/main/out/tradeoffs/res16/stress_strain.csv' using (100*column('axial_strain')):(column('tensile_stress_Pa')/1e3) with lines lw 1.5 title 'res16: N=16, 0.01 m/s', '/work/main/out/tradeoffs/res24/stress_strain.csv' using (100*column('axial_strain')):(column('tensile_stress_Pa')/1e3) with lines lw 1.5 title 'res24: N=24, 0.01 m/s', '/work/main/out/tradeoffs/res32/stress_strain.csv' using (100*column('axial_strain')):(column('tensile_stress_Pa')/1e3) with lines lw 1.5 title 'res32: N=32, 0.01 m/s', '/work/main/out/tradeoffs/res40/stress_strain.csv' using (100*column('axial_strain')):(column('tensile_stress_Pa')/1e3) with lines lw 1.5 title 'res40: N=40, 0.01 m/s', '/work/main/out/tradeoffs/ref/stress_strain.csv' using (100*column('axial_strain')):(column('tensile_stress_Pa')/1e3) with lines lw 1.5 title 'ref: N=64, 0.01 m/s'
set title 'N = 24: loading rate, local damping, ADR'
plot '/work/main/out/tradeoffs/rate24_0.003/stress_strain.csv' using (100*column('axial_strain')):(column('tensile_stress_Pa')/1e3) with lines lw 1.5 title 'rate24_0.003: N=24, 0.003 m/s', '/work/main/out/tradeoffs/res24/stress_strain.csv' using (100*column('axial_strain')):(column('tensile_stress_Pa')/1e3) with lines lw 1.5 title 'res24: N=24, 0.01 m/s', '/work/main/out/tradeoffs/rate24_0.03/stress_strain.csv' using (100*column('axial_strain')):(column('tensile_stress_Pa')/1e3) with lines lw 1.5 title 'rate24_0.03: N=24, 0.03 m/s', '/work/main/out/tradeoffs/rate24_0.1/stress_strain.csv' using (100*column('axial_strain')):(column('tensile_stress_Pa')/1e3) with lines lw 1.5 title 'rate24_0.1: N=24, 0.1 m/s', '/work/main/out/tradeoffs/damp0.3_0.1/stress_strain.csv' using (100*column('axial_strain')):(column('tensile_stress_Pa')/1e3) with lines lw 1.5 title 'damp0.3_0.1: N=24, 0.1 m/s, damping 0.3', '/work/main/out/tradeoffs/adr_0.01/stress_strain.csv' using (100*column('axial_strain')):(column('tensile_stress_Pa')/1e3) with lines lw 1.5 title 'adr_0.01: N=24, 0.01 m/s, ADR', '/work/main/out/tradeoffs/adr_0.03/stress_strain.csv' using (100*column('axial_strain')):(column('tensile_stress_Pa')/1e3) with lines lw 1.5 title 'adr_0.03: N=24, 0.03 m/s, ADR'
unset multiplot
