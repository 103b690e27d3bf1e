# Fig. 2a: friction mu(I) per C, law mu_d(I) g(I,C,K)
# re-render: cd figures && gnuplot fig2a.gp
set terminal pngcairo size 800,560 font ',11'
set output 'fig2a.png'
set title "Fig. 2a:\nfriction mu(I) per C, law mu_d(I) g(I,C,K) (K = 0.001)" noenhanced
set xlabel 'I' noenhanced
set ylabel 'mu' noenhanced
set logscale x
set key outside right noenhanced
set grid
set datafile commentschars '#'
set offsets graph 0.03, graph 0.03, graph 0.05, graph 0.05  # no point on the frame
plot 'fig2a.dat' index 0 using 1:2:3 with yerrorbars pt 7 lc 1 title 'C = 0', \
     'fig2a.law.dat' index 0 using 1:2 with lines lc 1 lw 2 notitle, \
     'fig2a.law.dat' index 1 using 1:2 with lines lc 1 dt 2 notitle, \
     'fig2a.dat' index 1 using 1:2:3 with yerrorbars pt 7 lc 2 title 'C = 0.5', \
     'fig2a.law.dat' index 2 using 1:2 with lines lc 2 lw 2 notitle, \
     'fig2a.law.dat' index 3 using 1:2 with lines lc 2 dt 2 notitle, \
     'fig2a.dat' index 2 using 1:2:3 with yerrorbars pt 7 lc 3 title 'C = 1', \
     'fig2a.law.dat' index 4 using 1:2 with lines lc 3 lw 2 notitle, \
     'fig2a.law.dat' index 5 using 1:2 with lines lc 3 dt 2 notitle, \
     'fig2a.dat' index 3 using 1:2:3 with yerrorbars pt 7 lc 4 title 'C = 2', \
     'fig2a.law.dat' index 6 using 1:2 with lines lc 4 lw 2 notitle, \
     'fig2a.law.dat' index 7 using 1:2 with lines lc 4 dt 2 notitle, \
     'fig2a.dat' index 4 using 1:2:3 with yerrorbars pt 7 lc 5 title 'C = 5', \
     'fig2a.law.dat' index 8 using 1:2 with lines lc 5 lw 2 notitle, \
     'fig2a.law.dat' index 9 using 1:2 with lines lc 5 dt 2 notitle, \
     'fig2a.dat' index 5 using 1:2:3 with yerrorbars pt 7 lc 6 title 'C = 10', \
     'fig2a.law.dat' index 10 using 1:2 with lines lc 6 lw 2 notitle, \
     'fig2a.law.dat' index 11 using 1:2 with lines lc 6 dt 2 notitle, \
     keyentry with lines lc 'black' lw 2 title 'fit: mu_d g', \
     keyentry with lines lc 'black' dt 2 title 'paper: mu_d g'
