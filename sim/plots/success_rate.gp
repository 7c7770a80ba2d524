# `trackgrasp sweep`: grasp success rate per cell of the sweep, with its 95% Wilson interval.
# Data: success_rate.dat (written by the sweep): "cell label" rate_pct lo_pct hi_pct runs.
#   gnuplot -e "datafile='success_rate.dat'; outfile='success_rate.png'" success_rate.gp
set terminal pngcairo size 1000,550 font ",10"
set output outfile
set title "Grasp success rate per sweep cell (95% Wilson interval)"
set ylabel "success (%)"
set yrange [0:105]
set grid ytics
set style fill solid 0.6 border -1
set boxwidth 0.6
set xtics rotate by -30
set key off
plot datafile using 0:2:xticlabels(1) with boxes lc rgb "#1f77b4", \
     datafile using 0:2:3:4 with yerrorbars lc rgb "black" pt 0
