# XY trajectory over one lap: truth, measurements, and each filter's prediction (made H
# seconds earlier) of where the train is. Columns: t, true x, true y, meas x, meas y, then
# one x,y pair per filter in the order of `filters` (a space-separated list). Each filter has
# its own colour, the same in every run (filter_colour); the filters named in `omit` (a
# space-separated list, may be empty) are left out of the plot.
set terminal pngcairo size 900,800 font ",10"
set output outfile
if (!exists("omit")) omit = ""
set title sprintf("XY: truth vs %s s predictions (one lap)", horizon)
set xlabel "x (m)"
set ylabel "y (m)"
set size ratio -1
set key outside right
set grid
n = words(filters)
omitted(name) = sum [k=1:words(omit)] (word(omit, k) eq name ? 1 : 0) > 0
filter_colour(name) = name eq "paper" ? "#d62728" : name eq "abg" ? "#ff7f0e" : \
                      name eq "cv" ? "#2ca02c" : name eq "ca" ? "#8c564b" : \
                      name eq "ctrv" ? "#9467bd" : name eq "imm" ? "#17becf" : \
                      name eq "local" ? "#e377c2" : name eq "best" ? "#1f77b4" : "#7f7f7f"
plot datafile using 4:5 with points pt 7 ps 0.25 lc rgb "#bbbbbb" title "measured", \
     datafile using 2:3 with lines lw 2 lc rgb "black" title "truth", \
     for [i=1:n] datafile using (column(4+2*i)):(omitted(word(filters, i)) ? NaN : column(5+2*i)) \
         with lines lw 1 lc rgb filter_colour(word(filters, i)) \
         title (omitted(word(filters, i)) ? "" : word(filters, i))
